// LidarOdometry's fit checks and recoveries (lidar_odometry.hpp): a registration from the
// prediction that fits poorly, or well below the recent scans, is retried from the
// relocalizer's yaw hypotheses and against the previous scan; the best fit wins.
#include <sstream>

#include "frontends/lidar/lidar_odometry.hpp"
#include "frontends/lidar/scan_pair_registration.hpp"

namespace fieldslam::frontends::lidar {
namespace {

// Frame-to-frame stages: from a 3 m radius (what a frame-to-frame GICP needs for a 50 degree
// turn between scans) down to the map's scale.
ScanPairOptions PreviousScanStages(const RegistrationOptions& registration) {
  ScanPairOptions pair;
  pair.voxel_sizes_m = {3.0, 1.5, 0.75};
  pair.radius_voxels = 1.0;
  pair.registration = registration;
  pair.registration.max_iterations = 30;
  return pair;
}

}  // namespace

void LidarOdometry::RegisterAndRecover(const std::vector<Eigen::Vector3d>& source,
                                       OdometryResult* result, Recovery recovery) {
  const VoxelHashMap& map = local_map_.voxels();
  result->sigma_m = threshold_.Sigma();
  const IcpRadii radii{3.0 * result->sigma_m, result->sigma_m};
  const IcpRadii information_radii{std::min(radii.max_correspondence_m, map.voxel_size()),
                                   radii.kernel_m};
  const RelocalizerOptions& reloc = options_.relocalizer;
  RegistrationResult reg =
      AlignPointsToMap(source, map, result->T_map_predicted, radii, options_.registration);
  // One search pass gives the information and the fit check.
  ComputeInformation(source, map, information_radii, options_.registration, &reg,
                     reloc.fit_radius_m, &result->predicted_fit);
  result->fit = result->predicted_fit;
  result->status = ScanStatus::kTracked;
  const bool poor = result->fit.inlier_ratio < reloc.min_inlier_ratio;
  // Not with an external prediction (an IMU): it is better than any recovery by inlier
  // ratio, which cannot tell positions apart along a direction the scene does not constrain.
  const bool below = recovery == Recovery::kWhenPoorOrBelow && !external_prediction_ &&
                     monitor_.Dropped(result->fit);
  if (poor || below || recovery == Recovery::kAlways) {
    if (poor) result->status = ScanStatus::kPoorFit;
    Recover(source, &reg, result);
  }
  result->T_map_scan = reg.T_target_source;
  result->registration = reg;
}

void LidarOdometry::Recover(const std::vector<Eigen::Vector3d>& source, RegistrationResult* reg,
                            OdometryResult* result) {
  const VoxelHashMap& map = local_map_.voxels();
  const RelocalizerOptions& reloc = options_.relocalizer;
  const IcpRadii information_radii{std::min(3.0 * result->sigma_m, map.voxel_size()),
                                   result->sigma_m};
  const IcpRadii fine{map.voxel_size(), 0.5 * reloc.fit_radius_m};
  const bool was_poor = result->status == ScanStatus::kPoorFit;
  std::string how;
  auto consider = [&](RegistrationResult candidate, const char* name) {
    FitQuality fit;
    ComputeInformation(source, map, information_radii, options_.registration, &candidate,
                       reloc.fit_radius_m, &fit);
    if (fit.inlier_ratio <= result->fit.inlier_ratio) return;
    *reg = candidate;
    result->fit = fit;
    how = name;
  };
  if (reloc.enabled) {
    const RelocalizationResult found =
        Relocalize(source, map, result->T_map_predicted, reloc, options_.registration);
    consider(AlignPointsToMap(source, map, found.T_map_scan, fine, options_.registration),
             "re-localization");
    RegistrationResult pair;
    if (reloc.previous_scan && !external_prediction_ &&
        RecoverFromPreviousScan(source, result->T_map_predicted, &pair)) {
      consider(AlignPointsToMap(source, map, pair.T_target_source, fine, options_.registration),
               "registration to the previous scan");
    }
  }
  const bool good = result->fit.inlier_ratio >= reloc.min_inlier_ratio;
  if (!how.empty() && good) result->status = ScanStatus::kRecovered;
  if (!how.empty() && !good) result->status = ScanStatus::kPoorFit;
  std::ostringstream s;
  s << "lidar scan at " << result->stamp_ns
    << " ns: " << (was_poor ? "poor fit" : "fit well below the recent scans'")
    << " from the prediction (inlier ratio " << result->predicted_fit.inlier_ratio
    << (was_poor ? "" : ", recent " + std::to_string(monitor_.Reference())) << "); ";
  if (result->status == ScanStatus::kRecovered) {
    s << "recovered by " << how;
  } else if (was_poor || !how.empty()) {
    s << "tracking failure";
  } else {
    s << "no recovery fits better";
  }
  s << " (inlier ratio " << result->fit.inlier_ratio << ")";
  result->note = s.str();
  logger_->Warn(result->note);
}

bool LidarOdometry::RecoverFromPreviousScan(const std::vector<Eigen::Vector3d>& source,
                                            const core::SE3& guess, RegistrationResult* reg) {
  if (previous_points_.empty() || source.empty()) return false;
  const RegistrationResult pair =
      RegisterScanPair(source, previous_points_, last_pose_.Inverse() * guess,
                       PreviousScanStages(options_.registration));
  if (!pair.T_target_source.translation.allFinite() || pair.inliers < 6) return false;
  *reg = pair;
  reg->T_target_source = last_pose_ * pair.T_target_source;
  return true;
}

void LidarOdometry::FlagSuspect(OdometryResult* result) {
  if (!initialized_ || result->status == ScanStatus::kSkipped) return;
  const bool poor = result->status == ScanStatus::kPoorFit;
  if (!poor && !monitor_.Dropped(result->fit)) {
    monitor_.Add(result->fit);
    return;
  }
  result->suspect = true;
  std::ostringstream s;
  s << "lidar scan at " << result->stamp_ns << " ns: suspect registration (inlier ratio "
    << result->fit.inlier_ratio << ", recent scans " << monitor_.Reference()
    << "); its pose may be wrong";
  logger_->Warn(s.str());
}

}  // namespace fieldslam::frontends::lidar
