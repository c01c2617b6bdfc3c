#include "frontends/lidar/relocalizer.hpp"

#include <cmath>

#include "core/units.hpp"

namespace fieldslam::frontends::lidar {

RelocalizationResult Relocalize(const std::vector<Eigen::Vector3d>& source, const VoxelHashMap& map,
                                const core::SE3& guess, const RelocalizerOptions& options,
                                const RegistrationOptions& registration) {
  RelocalizationResult best;
  best.T_map_scan = guess;
  if (source.empty() || map.Empty()) return best;
  std::vector<Eigen::Vector3d> subsample;
  const std::size_t stride =
      std::max<std::size_t>(1, source.size() / static_cast<std::size_t>(options.max_source_points));
  for (std::size_t i = 0; i < source.size(); i += stride) subsample.push_back(source[i]);

  VoxelHashMap coarse(options.coarse_voxel_m, 10);
  coarse.AddPoints(map.Points());
  RegistrationOptions stage = registration;
  stage.max_iterations = options.stage_iterations;
  stage.convergence_threshold = std::max(registration.convergence_threshold, 1e-3);
  const IcpRadii coarse_radii{options.coarse_voxel_m, 0.5 * options.coarse_voxel_m};
  const IcpRadii fine_radii{map.voxel_size(), 0.5 * options.fit_radius_m};

  const int n = std::max(1, static_cast<int>(std::round(360.0 / options.yaw_step_deg)));
  best.fit.inlier_ratio = -1.0;
  for (int k = 0; k < n; ++k) {
    // 0, +step, -step, +2 step, ... so ties favour small corrections.
    const int m = (k + 1) / 2 * (k % 2 == 1 ? 1 : -1);
    const double yaw = core::DegToRad(static_cast<double>(m) * options.yaw_step_deg);
    const core::SE3 start =
        guess * core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                          Eigen::Vector3d::Zero());
    const RegistrationResult c = AlignPointsToMap(subsample, coarse, start, coarse_radii, stage);
    const RegistrationResult f =
        AlignPointsToMap(subsample, map, c.T_target_source, fine_radii, stage);
    const FitQuality fit = EvaluateFit(subsample, map, f.T_target_source, options.fit_radius_m);
    ++best.hypotheses;
    if (fit.inlier_ratio > best.fit.inlier_ratio) {
      best.fit = fit;
      best.T_map_scan = f.T_target_source;
      best.yaw_offset_rad = yaw;
    }
  }
  return best;
}

}  // namespace fieldslam::frontends::lidar
