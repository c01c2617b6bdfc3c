#include "frontends/lidar/sweep_registration.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>  // parallel_deterministic_reduce

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace fieldslam::frontends::lidar {
namespace {

constexpr std::size_t kGrain = 512;
constexpr int kCycleSteps = 3;
constexpr double kCycleFactor = 10.0;
using Matrix12d = Eigen::Matrix<double, 12, 12>;
using Vector12d = Eigen::Matrix<double, 12, 1>;

/// Normal equations of one step in (d_begin, d_end), blocks bb, be, ee of the 12x12 system.
struct SweepSystem {
  core::Matrix6d Hbb = core::Matrix6d::Zero();
  core::Matrix6d Hbe = core::Matrix6d::Zero();
  core::Matrix6d Hee = core::Matrix6d::Zero();
  core::Vector6d gb = core::Vector6d::Zero();
  core::Vector6d ge = core::Vector6d::Zero();
  std::size_t count = 0;
  double sse = 0.0;
  double range2 = 0.0;  // Sum of |x - sensor|^2 over the matches, m^2.

  void Join(const SweepSystem& o) {
    Hbb += o.Hbb;
    Hbe += o.Hbe;
    Hee += o.Hee;
    gb += o.gb;
    ge += o.ge;
    count += o.count;
    sse += o.sse;
    range2 += o.range2;
  }
};

SweepSystem BuildSweepSystem(const TimedPoints& source, const VoxelHashMap& map,
                             const core::SE3& begin, const core::Vector6d& xi, double duration_s,
                             const IcpRadii& radii, bool match_planes) {
  const Eigen::Matrix3d R = begin.rotation.toRotationMatrix();
  const Eigen::Vector3d& t = begin.translation;
  const double k = radii.kernel_m;
  const double k2 = k * k;
  const double inv_duration = 1.0 / duration_s;
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, source.points.size(), kGrain), SweepSystem(),
      [&](const tbb::blocked_range<std::size_t>& range, SweepSystem acc) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          const double a = std::clamp(source.time_s[i] * inv_duration, 0.0, 1.0);
          const Eigen::Vector3d phi = a * xi.tail<3>();
          const Eigen::Vector3d v = a * xi.head<3>();
          const Eigen::Vector3d in_begin =
              core::ExpSO3(phi) * source.points[i] + v + 0.5 * phi.cross(v);
          const Eigen::Vector3d x = R * in_begin + t;
          const Neighbor nn = match_planes ? map.ClosestPlane(x, radii.max_correspondence_m)
                                           : map.ClosestNeighbor(x, radii.max_correspondence_m);
          if (!nn.found || !nn.planar) continue;
          const double r = nn.normal.dot(x - nn.point);
          const double w = k2 / ((k + r * r) * (k + r * r));
          core::Vector6d J;
          J.head<3>() = nn.normal;
          J.tail<3>() = x.cross(nn.normal);
          const core::Matrix6d M = (w * J) * J.transpose();
          const double b = 1.0 - a;
          acc.Hbb.noalias() += (b * b) * M;
          acc.Hbe.noalias() += (a * b) * M;
          acc.Hee.noalias() += (a * a) * M;
          acc.gb.noalias() += (b * w * r) * J;
          acc.ge.noalias() += (a * w * r) * J;
          acc.count += 1;
          acc.sse += nn.distance2;
          acc.range2 += (R * in_begin).squaredNorm();
        }
        return acc;
      },
      [](SweepSystem a, const SweepSystem& b) {
        a.Join(b);
        return a;
      });
}

/// The step with solution remapping (registration.cpp RemappedStep) on the rigid part: the
/// sweep's rigid system (d_begin = d_end) is taken about the sensor, rotations scaled by the RMS
/// range L, normalized per match; both poses keep the guess along its eigen-directions below
/// `min_fraction`. The begin/end difference modes are not thresholded (they are weaker by
/// nature: measured normalized eigenvalues 0.002-0.03 on the Ouster, where the rigid ones are
/// 0.07-0.2); min_fraction 0 solves the whole system.
Vector12d SolveRemapped(const SweepSystem& system, const Matrix12d& H, const Vector12d& g,
                        const Eigen::Vector3d& c, double L, double min_fraction) {
  Eigen::Matrix<double, 6, Eigen::Dynamic> Q = core::Matrix6d::Identity();
  if (min_fraction > 0.0) {
    core::Matrix6d A = core::Matrix6d::Identity();
    A.topRightCorner<3, 3>() = core::Hat(c);
    core::Matrix6d S = core::Matrix6d::Identity();
    S.bottomRightCorner<3, 3>() *= 1.0 / L;
    const double n = static_cast<double>(std::max<std::size_t>(1, system.count));
    const core::Matrix6d rigid = system.Hbb + system.Hbe + system.Hbe.transpose() + system.Hee;
    const Eigen::SelfAdjointEigenSolver<core::Matrix6d> eig(S * A.transpose() * rigid * A * S / n);
    int kept = 0;
    for (int i = 0; i < 6; ++i) kept += eig.eigenvalues()[i] >= min_fraction ? 1 : 0;
    Q.resize(6, kept);
    for (int i = 6 - kept, j = 0; i < 6; ++i, ++j) Q.col(j) = A * S * eig.eigenvectors().col(i);
  }
  const Eigen::Index m = Q.cols();
  if (m == 0) return Vector12d::Zero();
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(12, 2 * m);
  P.block(0, 0, 6, m) = Q;
  P.block(6, m, 6, m) = Q;
  const Eigen::MatrixXd Hr = P.transpose() * H * P;
  const Eigen::VectorXd z = Hr.ldlt().solve(-(P.transpose() * g));
  return P * z;
}

/// The velocity prior r = (E.t - B.t) - q (B.t - previous), q = duration / dt, weight
/// velocity_weight n, added to the system in (d_begin, d_end); a left perturbation Exp(d) moves
/// a position p by rho + phi x p.
void AddVelocityPrior(const SweepPrior& prior, const core::SE3& B, const core::SE3& E, double n,
                      Matrix12d* H, Vector12d* g) {
  const double q = prior.interval_ratio;
  const Eigen::Vector3d r =
      E.translation - B.translation - q * (B.translation - prior.previous_position);
  Eigen::Matrix<double, 3, 12> J;
  J << -(1.0 + q) * Eigen::Matrix3d::Identity(), (1.0 + q) * core::Hat(B.translation),
      Eigen::Matrix3d::Identity(), -core::Hat(E.translation);
  const double w = prior.velocity_weight * n;
  H->noalias() += w * J.transpose() * J;
  g->noalias() += w * J.transpose() * r;
}

}  // namespace

core::Vector6d SweepRegistrationResult::Twist() const {
  if (!(duration_s > 0.0)) return core::Vector6d::Zero();
  return core::LogSE3(T_map_begin.Inverse() * T_map_end) / duration_s;
}

SweepRegistrationResult AlignSweepToMap(const TimedPoints& source, const VoxelHashMap& map,
                                        const core::SE3& begin, const core::SE3& end,
                                        const IcpRadii& radii, const RegistrationOptions& options,
                                        const SweepPrior& prior) {
  SweepRegistrationResult result;
  result.T_map_begin = begin;
  result.T_map_end = end;
  result.duration_s = SweepDuration(source);
  if (map.Empty() || source.points.empty() || !(result.duration_s > 0.0)) return result;
  core::SE3 B = begin;
  core::SE3 E = end;
  SweepSystem system;
  int small_steps = 0;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    const core::Vector6d xi = core::LogSE3(B.Inverse() * E);
    system =
        BuildSweepSystem(source, map, B, xi, result.duration_s, radii, options.match_voxel_planes);
    result.iterations = iteration + 1;
    if (system.count < 12) break;
    Matrix12d H;
    H << system.Hbb, system.Hbe, system.Hbe.transpose(), system.Hee;
    Vector12d g;
    g << system.gb, system.ge;
    const double n = static_cast<double>(system.count);
    const double L2 = std::max(system.range2 / n, 1e-6);
    if (prior.begin_weight > 0.0) {
      // Location consistency: B = Exp(e) B_prior, cost e^T W e / 2, W = weight n diag(1, L^2).
      const core::Vector6d e = core::LogSE3(B * prior.T_map_begin.Inverse());
      core::Vector6d w;
      w << 1.0, 1.0, 1.0, L2, L2, L2;
      w *= prior.begin_weight * n;
      H.topLeftCorner<6, 6>() += w.asDiagonal();
      g.head<6>() += w.cwiseProduct(e);
    }
    if (prior.velocity_weight > 0.0) AddVelocityPrior(prior, B, E, n, &H, &g);
    const Vector12d dx =
        SolveRemapped(system, H, g, B.translation, std::sqrt(L2), options.remap_fraction);
    if (!dx.allFinite()) break;
    B = core::ExpSE3(dx.head<6>()) * B;
    E = core::ExpSE3(dx.tail<6>()) * E;
    // Converged: a step below the threshold, or kCycleSteps steps in a row below
    // kCycleFactor times it (a limit cycle of correspondences flipping in and out: measured
    // on the Ouster, 100 iterations alternating between 1.2e-4 and 2e-4 with one match more
    // or less).
    small_steps = dx.norm() < kCycleFactor * options.convergence_threshold ? small_steps + 1 : 0;
    if (dx.norm() < options.convergence_threshold || small_steps >= kCycleSteps) {
      result.converged = true;
      break;
    }
  }
  result.T_map_begin = B;
  result.T_map_end = E;
  result.inliers = system.count;
  result.rms_residual_m =
      system.count > 0 ? std::sqrt(system.sse / static_cast<double>(system.count)) : 0.0;
  return result;
}

}  // namespace fieldslam::frontends::lidar
