#pragma once
// Private state of backends::Estimator shared by estimator.cpp and estimator_finish.cpp.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "backends/estimator.hpp"
#include "backends/factor_builder.hpp"

namespace fieldslam::backends {

/// Everything a keyframe's construction collects from the frontends, and the archive of all
/// constraints for the final batch.
struct Estimator::Impl {
  std::vector<core::RelativePoseConstraint> new_relative;
  std::vector<core::ImuConstraint> new_imu;
  std::vector<core::StereoLandmarkObservation> new_observations;
  LandmarkBook landmarks;  // tight visual coupling: inverse-depth landmarks (archive included)
  std::vector<core::PositionConstraint> pending_positions;  // not yet bracketed
  std::vector<WindowFactor> archive;                        // every non-GNSS factor
  std::vector<core::PositionConstraint> archive_positions;  // every GNSS position
  bool alignment_in_window = false;
  bool alignment_changed = false;
  // Path of the window's newest keyframe since the alignment entered the window (m), the last
  // position counted, and whether the window now holds the alignment fixed.
  double alignment_path_m = 0.0;
  std::optional<Eigen::Vector3d> alignment_path_last;
  bool alignment_held = false;
};

}  // namespace fieldslam::backends
