#include "frontends/lidar/scan_pair_registration.hpp"

#include "frontends/lidar/voxel_downsample.hpp"

namespace fieldslam::frontends::lidar {

RegistrationResult RegisterScanPair(const std::vector<Eigen::Vector3d>& source,
                                    const std::vector<Eigen::Vector3d>& target,
                                    const core::SE3& guess, const ScanPairOptions& options) {
  RegistrationResult result;
  result.T_target_source = guess;
  int iterations = 0;
  for (const double& voxel : options.voxel_sizes_m) {
    VoxelHashMap map(voxel, options.max_points_per_voxel);
    map.AddPoints(target);
    const std::vector<Eigen::Vector3d> sampled = VoxelDownsample(source, 0.5 * voxel);
    const IcpRadii radii{options.radius_voxels * voxel, 0.5 * options.radius_voxels * voxel};
    result = AlignPointsToMap(sampled, map, result.T_target_source, radii, options.registration);
    iterations += result.iterations;
    if (&voxel == &options.voxel_sizes_m.back()) {
      ComputeInformation(sampled, map, IcpRadii{voxel, radii.kernel_m}, options.registration,
                         &result);
    }
  }
  result.iterations = iterations;
  return result;
}

}  // namespace fieldslam::frontends::lidar
