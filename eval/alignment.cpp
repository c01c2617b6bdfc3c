#include "eval/alignment.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace fieldslam::eval {

const char* ToString(AlignmentMode mode) {
  switch (mode) {
    case AlignmentMode::kNone:
      return "none";
    case AlignmentMode::kSE3:
      return "se3";
    case AlignmentMode::kSim3:
      return "sim3";
    case AlignmentMode::kScaleOnly:
      return "scale";
    case AlignmentMode::kOrigin:
      return "origin";
  }
  return "unknown";
}

Eigen::Matrix4d Alignment::Sim3Matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

namespace {

/// Umeyama over n point pairs given by accessors x(i), y(i); sums run in index order like
/// evo's loop over the columns.
template <typename X, typename Y>
UmeyamaResult UmeyamaImpl(std::size_t n, X&& x, Y&& y, bool with_scale) {
  if (n < 3) {
    core::ThrowNumerical("alignment needs at least 3 associated poses, got " + std::to_string(n));
  }
  Eigen::Vector3d mean_x = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_y = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mean_x += x(i);
    mean_y += y(i);
  }
  const double inv_n = 1.0 / static_cast<double>(n);
  mean_x *= inv_n;
  mean_y *= inv_n;
  double sq = 0.0;
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d xc = x(i) - mean_x;
    const Eigen::Vector3d yc = y(i) - mean_y;
    sq += xc.squaredNorm();
    outer.noalias() += yc * xc.transpose();
  }
  const double sigma_x = inv_n * sq;
  const Eigen::Matrix3d cov = inv_n * outer;
  if (!cov.allFinite()) core::ThrowNumerical("alignment: positions are not finite");
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  // evo: rank (singular values > machine eps) below m - 1 is degenerate. Relative to the
  // largest value as well, so that collinear points far from the origin are caught too.
  const double eps = std::numeric_limits<double>::epsilon();
  if (!(d(1) > eps) || d(1) <= 1e-12 * d(0)) {
    core::ThrowNumerical(
        "degenerate alignment: the positions are collinear or identical (covariance rank < 2)");
  }
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s(2, 2) = -1.0;
  UmeyamaResult r;
  r.rotation = svd.matrixU() * s * svd.matrixV().transpose();
  r.singular_values = d;
  if (with_scale) {
    if (!(sigma_x > 0.0)) core::ThrowNumerical("Sim3 alignment: the estimate has zero spread");
    r.scale = (d.asDiagonal() * s).trace() / sigma_x;
  }
  r.translation = mean_y - r.scale * (r.rotation * mean_x);
  return r;
}

}  // namespace

UmeyamaResult Umeyama(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y, bool with_scale) {
  if (x.cols() != y.cols()) core::ThrowInvalidArgument("Umeyama: point sets differ in size");
  return UmeyamaImpl(
      static_cast<std::size_t>(x.cols()),
      [&x](std::size_t i) -> Eigen::Vector3d { return x.col(static_cast<Eigen::Index>(i)); },
      [&y](std::size_t i) -> Eigen::Vector3d { return y.col(static_cast<Eigen::Index>(i)); },
      with_scale);
}

Alignment EstimateAlignment(const std::vector<Pose34>& ref, const std::vector<Pose34>& est,
                            const AlignmentOptions& options) {
  if (ref.size() != est.size()) {
    core::ThrowInvalidArgument("alignment needs associated trajectories of equal length");
  }
  Alignment a;
  a.mode = options.mode;
  if (options.mode == AlignmentMode::kNone) return a;
  if (est.empty()) core::ThrowNumerical("cannot align an empty trajectory");
  if (options.mode == AlignmentMode::kOrigin) {
    const Eigen::Matrix3d r_ref = ref[0].leftCols<3>();
    const Eigen::Matrix3d r_est_inv = est[0].leftCols<3>().transpose();
    a.rotation = r_ref * r_est_inv;
    a.translation = ref[0].col(3) + r_ref * (-r_est_inv * est[0].col(3));
    a.poses_used = 1;
    return a;
  }
  if (options.n_to_align == 0 || options.n_to_align < -1) {
    core::ThrowInvalidArgument("n_to_align must be positive (or -1 for all poses)");
  }
  std::size_t n = est.size();
  if (options.n_to_align > 0 && static_cast<std::size_t>(options.n_to_align) < n) {
    n = static_cast<std::size_t>(options.n_to_align);
  }
  const bool with_scale =
      options.mode == AlignmentMode::kSim3 || options.mode == AlignmentMode::kScaleOnly;
  const UmeyamaResult u = UmeyamaImpl(
      n, [&est](std::size_t i) -> Eigen::Vector3d { return est[i].col(3); },
      [&ref](std::size_t i) -> Eigen::Vector3d { return ref[i].col(3); }, with_scale);
  a.rotation = u.rotation;
  a.translation = u.translation;
  a.scale = u.scale;
  a.poses_used = n;
  return a;
}

std::vector<Pose34> ApplyAlignment(const Alignment& a, const std::vector<Pose34>& est) {
  std::vector<Pose34> out(est);
  ApplyAlignmentInPlace(a, out);
  return out;
}

void ApplyAlignmentInPlace(const Alignment& a, std::vector<Pose34>& out) {
  switch (a.mode) {
    case AlignmentMode::kNone:
      break;
    case AlignmentMode::kScaleOnly:
      for (auto& p : out) p.col(3) *= a.scale;
      break;
    case AlignmentMode::kSE3:
    case AlignmentMode::kSim3:
    case AlignmentMode::kOrigin:
      for (auto& p : out) {
        const Eigen::Vector3d t = a.scale * p.col(3);
        p.leftCols<3>() = a.rotation * p.leftCols<3>();
        p.col(3) = a.rotation * t + a.translation;
      }
      break;
  }
}

}  // namespace fieldslam::eval
