#include "eval/alignment.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <optional>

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

/// SE(3) / Sim(3) alignment of a straight path (collinear positions, not all equal): the
/// positions fix the line's direction, the rotation about it comes from the orientations (the
/// chordal mean of R_ref R_est^T, turned minimally so that it maps the estimate's line onto the
/// reference's). Umeyama (and evo) refuse such paths; the APE of the positions does not depend
/// on the rotation about the line, so any consistent choice gives the same position errors.
std::optional<UmeyamaResult> AlignStraightPath(const std::vector<Pose34>& ref,
                                               const std::vector<Pose34>& est, std::size_t n,
                                               bool with_scale) {
  Eigen::Vector3d mean_x = Eigen::Vector3d::Zero(), mean_y = Eigen::Vector3d::Zero();
  Eigen::Matrix3d orientations = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mean_x += est[i].col(3);
    mean_y += ref[i].col(3);
    orientations += ref[i].leftCols<3>() * est[i].leftCols<3>().transpose();
  }
  mean_x /= static_cast<double>(n);
  mean_y /= static_cast<double>(n);
  Eigen::Matrix3d cov_x = Eigen::Matrix3d::Zero(), cov_y = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d xc = est[i].col(3) - mean_x, yc = ref[i].col(3) - mean_y;
    cov_x.noalias() += xc * xc.transpose();
    cov_y.noalias() += yc * yc.transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> sx(cov_x, Eigen::ComputeFullU);
  const Eigen::JacobiSVD<Eigen::Matrix3d> sy(cov_y, Eigen::ComputeFullU);
  if (!(sx.singularValues()(0) > 0.0) || !(sy.singularValues()(0) > 0.0)) return std::nullopt;
  const Eigen::Vector3d ux = sx.matrixU().col(0);
  Eigen::Vector3d uy = sy.matrixU().col(0);
  double along = 0.0;  // the lines' directions agree in sign when the projections correlate
  for (std::size_t i = 0; i < n; ++i)
    along += (ref[i].col(3) - mean_y).dot(uy) * (est[i].col(3) - mean_x).dot(ux);
  if (along < 0.0) uy = -uy;
  const Eigen::JacobiSVD<Eigen::Matrix3d> so(orientations,
                                             Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  if ((so.matrixU() * so.matrixV().transpose()).determinant() < 0.0) fix(2, 2) = -1.0;
  const Eigen::Matrix3d mean_rotation = so.matrixU() * fix * so.matrixV().transpose();
  UmeyamaResult r;
  r.rotation =
      Eigen::Quaterniond::FromTwoVectors(mean_rotation * ux, uy).toRotationMatrix() * mean_rotation;
  r.singular_values = sy.singularValues();
  if (with_scale) {
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d xc = est[i].col(3) - mean_x;
      num += (ref[i].col(3) - mean_y).dot(r.rotation * xc);
      den += xc.squaredNorm();
    }
    r.scale = num / den;
  }
  r.translation = mean_y - r.scale * (r.rotation * mean_x);
  return r;
}

bool Collinear(const std::vector<Pose34>& poses, std::size_t n) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) mean += poses[i].col(3);
  mean /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d c = poses[i].col(3) - mean;
    cov.noalias() += c * c.transpose();
  }
  const Eigen::Vector3d d = Eigen::JacobiSVD<Eigen::Matrix3d>(cov).singularValues();
  return d(0) > 0.0 && d(1) <= 1e-12 * d(0);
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
  std::optional<UmeyamaResult> straight;
  if (n >= 3 && (Collinear(ref, n) || Collinear(est, n))) {
    straight = AlignStraightPath(ref, est, n, with_scale);
    if (straight) {
      a.note =
          "the path is straight: the rotation about it was taken from the orientations "
          "(Umeyama and evo refuse collinear positions)";
    }
  }
  const UmeyamaResult u =
      straight
          ? *straight
          : UmeyamaImpl(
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
