#include "frontends/lidar/registration.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>  // parallel_deterministic_reduce

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace fieldslam::frontends::lidar {
namespace {

constexpr std::size_t kGrain = 512;
// A registration whose normal equations repeat one of the last kCycleIterations while its step
// is below kCycleStep (m, rad) is cycling between correspondence sets.
constexpr std::size_t kCycleIterations = 4;
constexpr double kCycleStep = 0.01;

/// Normal equations of one ICP step (upper-left blocks assembled at the end).
struct LinearSystem {
  core::Matrix6d JTJ = core::Matrix6d::Zero();
  core::Vector6d JTr = core::Vector6d::Zero();
  std::size_t count = 0;
  double sse = 0.0;
  double range2 = 0.0;  // Sum of |p - t|^2 over the matches, m^2.

  void Join(const LinearSystem& o) {
    JTJ += o.JTJ;
    JTr += o.JTr;
    count += o.count;
    sse += o.sse;
    range2 += o.range2;
  }
};

// Squared distance beyond which a plane match is not used (options.max_plane_match_m; off: inf).
double MaxPlaneMatch2(const RegistrationOptions& options) {
  return options.max_plane_match_m > 0.0 ? options.max_plane_match_m * options.max_plane_match_m
                                         : std::numeric_limits<double>::infinity();
}

/// One step's normal equations at pose (R, t): fused correspondence search and accumulation.
/// Planar match (normal n): r = n.(p - q), J = [n; p x n]. Other match: r = p - q,
/// J = [I, -[p]x], J^T J = [I, -[p]x; [p]x, |p|^2 I - p p^T], J^T r = [r; p x r].
LinearSystem BuildLinearSystem(const std::vector<Eigen::Vector3d>& source, const VoxelHashMap& map,
                               const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                               const IcpRadii& radii, bool point_to_point, bool match_planes,
                               double max_plane_match2) {
  const double k = radii.kernel_m;
  const double k2 = k * k;
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, source.size(), kGrain), LinearSystem(),
      [&](const tbb::blocked_range<std::size_t>& range, LinearSystem acc) {
        // Point-to-point terms in closed form, assembled once per chunk.
        Eigen::Vector3d sum_p = Eigen::Vector3d::Zero();
        Eigen::Matrix3d sum_pp = Eigen::Matrix3d::Zero();
        Eigen::Vector3d sum_r = Eigen::Vector3d::Zero();
        Eigen::Vector3d sum_pxr = Eigen::Vector3d::Zero();
        double sum_w = 0.0;
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          const Eigen::Vector3d p = R * source[i] + t;
          const Neighbor nn = match_planes && !point_to_point
                                  ? map.ClosestPlane(p, radii.max_correspondence_m)
                                  : map.ClosestNeighbor(p, radii.max_correspondence_m);
          if (!nn.found) continue;
          const Eigen::Vector3d d = p - nn.point;
          if (!nn.planar && !point_to_point) continue;
          if (nn.planar && nn.distance2 > max_plane_match2) continue;
          acc.count += 1;
          acc.sse += nn.distance2;
          acc.range2 += (p - t).squaredNorm();
          if (nn.planar) {
            const double r = nn.normal.dot(d);
            const double w = k2 / ((k + r * r) * (k + r * r));
            core::Vector6d J;
            J.head<3>() = nn.normal;
            J.tail<3>() = p.cross(nn.normal);
            acc.JTJ.noalias() += (w * J) * J.transpose();
            acc.JTr.noalias() += (w * r) * J;
          } else {
            const double r2 = d.squaredNorm();
            const double w = k2 / ((k + r2) * (k + r2));
            sum_w += w;
            sum_p += w * p;
            sum_pp.noalias() += (w * p) * p.transpose();
            sum_r += w * d;
            sum_pxr += w * p.cross(d);
          }
        }
        acc.JTJ.topLeftCorner<3, 3>() += sum_w * Eigen::Matrix3d::Identity();
        acc.JTJ.topRightCorner<3, 3>() += -core::Hat(sum_p);
        acc.JTJ.bottomLeftCorner<3, 3>() += core::Hat(sum_p);
        acc.JTJ.bottomRightCorner<3, 3>() += sum_pp.trace() * Eigen::Matrix3d::Identity() - sum_pp;
        acc.JTr.head<3>() += sum_r;
        acc.JTr.tail<3>() += sum_pxr;
        return acc;
      },
      [](LinearSystem a, const LinearSystem& b) {
        a.Join(b);
        return a;
      });
}

/// True when `system` has the match count and (to 1e-9 relative) the squared error of one of
/// the recent iterations.
bool RepeatsRecent(const std::array<std::pair<std::size_t, double>, kCycleIterations>& recent,
                   const LinearSystem& system) {
  return std::any_of(recent.begin(), recent.end(), [&](const auto& r) {
    return r.first == system.count && r.first > 0 &&
           std::abs(r.second - system.sse) <= 1e-9 * system.sse;
  });
}

/// The Gauss-Newton step restricted to the well-constrained directions (solution remapping,
/// Zhang, Kaess and Singh 2016): the system is taken about the sensor position c (tangent
/// (v', w) with v = v' + c x w), scaled unit-free (rotation by the RMS range, per match) and
/// eigen-decomposed as a whole, so that coupled modes (a slide along a curved canal with the
/// yaw that keeps its banks aligned) are found; directions whose normalized eigenvalue is below
/// `min_fraction` get no update (they keep the initial guess).
core::Vector6d RemappedStep(const LinearSystem& system, const Eigen::Vector3d& c,
                            double min_fraction) {
  core::Matrix6d A = core::Matrix6d::Identity();
  A.topRightCorner<3, 3>() = core::Hat(c);
  // The same analysis as the degeneracy report (degeneracy.hpp AnalyzeModes).
  const HessianModes modes =
      AnalyzeModes(A.transpose() * system.JTJ * A, system.count, system.range2);
  const double n = static_cast<double>(std::max<std::size_t>(1, system.count));
  const core::Matrix6d S = modes.Scale();
  const core::Vector6d g = S * A.transpose() * system.JTr / n;
  core::Vector6d y = core::Vector6d::Zero();
  for (int i = 0; i < 6; ++i) {
    const double lambda = modes.eigenvalues[i];
    if (!(lambda >= min_fraction)) continue;
    const core::Vector6d v = modes.directions.col(i);
    y -= v * (v.dot(g) / lambda);
  }
  return A * S * y;
}

}  // namespace

RegistrationResult AlignPointsToMap(const std::vector<Eigen::Vector3d>& source,
                                    const VoxelHashMap& map, const core::SE3& initial,
                                    const IcpRadii& radii, const RegistrationOptions& options) {
  RegistrationResult result;
  result.T_target_source = initial;
  result.num_source = source.size();
  if (map.Empty() || source.empty()) return result;
  core::SE3 T = initial;
  LinearSystem system;
  std::array<std::pair<std::size_t, double>, kCycleIterations> recent{};  // (count, sse)
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    system = BuildLinearSystem(source, map, T.rotation.toRotationMatrix(), T.translation, radii,
                               options.point_to_point, options.match_voxel_planes,
                               MaxPlaneMatch2(options));
    result.iterations = iteration + 1;
    if (system.count < 6) break;
    const core::Vector6d dx = options.remap_fraction > 0.0
                                  ? RemappedStep(system, T.translation, options.remap_fraction)
                                  : core::Vector6d(system.JTJ.ldlt().solve(-system.JTr));
    if (!dx.allFinite()) break;
    T = core::ExpSE3(dx) * T;
    if (dx.norm() < options.convergence_threshold) {
      result.converged = true;
      break;
    }
    if (options.stop_on_cycle && dx.norm() < kCycleStep && RepeatsRecent(recent, system)) {
      result.converged = true;
      break;
    }
    recent[static_cast<std::size_t>(iteration) % recent.size()] = {system.count, system.sse};
  }
  result.T_target_source = T;
  result.inliers = system.count;
  result.inlier_ratio = static_cast<double>(system.count) /
                        static_cast<double>(std::max<std::size_t>(1, source.size()));
  result.rms_residual_m =
      system.count > 0 ? std::sqrt(system.sse / static_cast<double>(system.count)) : 0.0;
  return result;
}

namespace {

struct InformationSum {
  core::Matrix6d H = core::Matrix6d::Zero();
  double weight_sum = 0.0;
  double weighted_range2_sum = 0.0;
  std::size_t count = 0;
  double range2_sum = 0.0;
  std::size_t fit_inliers = 0;
  double fit_sse = 0.0;
};

}  // namespace

void ComputeInformation(const std::vector<Eigen::Vector3d>& source, const VoxelHashMap& map,
                        const IcpRadii& radii, const RegistrationOptions& options,
                        RegistrationResult* result, double fit_radius_m, FitQuality* fit) {
  const double fit_radius2 = fit_radius_m * fit_radius_m;
  const double search_radius = fit != nullptr ? std::max(radii.max_correspondence_m, fit_radius_m)
                                              : radii.max_correspondence_m;
  const double max_match2 =
      std::min(radii.max_correspondence_m * radii.max_correspondence_m, MaxPlaneMatch2(options));
  const Eigen::Matrix3d R = result->T_target_source.rotation.toRotationMatrix();
  const Eigen::Vector3d t = result->T_target_source.translation;
  const double k2 = radii.kernel_m * radii.kernel_m;
  const InformationSum sum = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, source.size(), kGrain), InformationSum(),
      [&](const tbb::blocked_range<std::size_t>& range, InformationSum acc) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          const Eigen::Vector3d& s = source[i];
          const Eigen::Vector3d p = R * s + t;
          const Neighbor nn = options.match_voxel_planes ? map.ClosestPlane(p, search_radius)
                                                         : map.ClosestNeighbor(p, search_radius);
          if (!nn.found) continue;
          if (nn.distance2 <= fit_radius2) {
            acc.fit_inliers += 1;
            acc.fit_sse += nn.distance2;
          }
          if (!nn.planar || nn.distance2 > max_match2) continue;
          const Eigen::Vector3d n_source = R.transpose() * nn.normal;
          const double e = n_source.dot(R.transpose() * (p - nn.point));
          const double w = k2 / ((radii.kernel_m + e * e) * (radii.kernel_m + e * e));
          core::Vector6d J;
          J.head<3>() = n_source;
          J.tail<3>() = s.cross(n_source);  // n^T (-[s]x) = (s x n)^T.
          acc.H.noalias() += w * J * J.transpose();
          acc.weight_sum += w;
          acc.weighted_range2_sum += w * s.squaredNorm();
          acc.count += 1;
          acc.range2_sum += s.squaredNorm();
        }
        return acc;
      },
      [](InformationSum a, const InformationSum& b) {
        a.H += b.H;
        a.weight_sum += b.weight_sum;
        a.weighted_range2_sum += b.weighted_range2_sum;
        a.count += b.count;
        a.range2_sum += b.range2_sum;
        a.fit_inliers += b.fit_inliers;
        a.fit_sse += b.fit_sse;
        return a;
      });
  if (fit != nullptr) {
    fit->inliers = sum.fit_inliers;
    fit->inlier_ratio =
        source.empty() ? 0.0
                       : static_cast<double>(sum.fit_inliers) / static_cast<double>(source.size());
    fit->rms_residual_m =
        sum.fit_inliers > 0 ? std::sqrt(sum.fit_sse / static_cast<double>(sum.fit_inliers)) : 0.0;
  }
  result->hessian = sum.H;
  // The 6x6 modes at the remapping's threshold when it runs: the flagged modes are the ones
  // ICP held at the prediction.
  const double mode_threshold =
      options.remap_fraction > 0.0 ? options.remap_fraction : options.min_plane_fraction;
  result->degeneracy =
      AnalyzeDegeneracy(sum.H, {sum.count, sum.range2_sum, sum.weight_sum, sum.weighted_range2_sum},
                        mode_threshold, options.min_plane_fraction);
}

FitQuality EvaluateFit(const std::vector<Eigen::Vector3d>& source, const VoxelHashMap& map,
                       const core::SE3& pose, double radius_m) {
  FitQuality fit;
  if (source.empty() || map.Empty()) return fit;
  const Eigen::Matrix3d R = pose.rotation.toRotationMatrix();
  const Eigen::Vector3d t = pose.translation;
  using Sum = std::pair<std::size_t, double>;
  const Sum sum = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, source.size(), kGrain), Sum(0, 0.0),
      [&](const tbb::blocked_range<std::size_t>& range, Sum acc) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          const Neighbor nn = map.ClosestNeighbor(R * source[i] + t, radius_m);
          if (!nn.found) continue;
          acc.first += 1;
          acc.second += nn.distance2;
        }
        return acc;
      },
      [](Sum a, const Sum& b) { return Sum(a.first + b.first, a.second + b.second); });
  fit.inliers = sum.first;
  fit.inlier_ratio = static_cast<double>(sum.first) / static_cast<double>(source.size());
  fit.rms_residual_m = sum.first > 0 ? std::sqrt(sum.second / static_cast<double>(sum.first)) : 0.0;
  return fit;
}

}  // namespace fieldslam::frontends::lidar
