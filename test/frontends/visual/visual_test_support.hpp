#pragma once
// Shared helpers of the visual frontend tests: load stereo sequences through io/, run the
// odometry, and score a trajectory with eval/ (SE(3) Umeyama APE, per-frame RPE).

#include <string>
#include <vector>

#include "core/calibration.hpp"
#include "core/measurements.hpp"
#include "frontends/visual/stereo_odometry.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::frontends::visual::test {

/// A stereo sequence in memory.
struct StereoSequence {
  core::StereoCalibration calibration;
  std::vector<core::StereoFrame> frames;
};

/// A rectified 320x240 rig with a 0.1 m baseline (f = 300 px).
core::StereoCalibration SmallRig();

/// KITTI sequence `sequence` below `path` (io::OpenKitti, stereo only).
StereoSequence LoadKitti(const std::string& path, const std::string& sequence);
/// EuRoC mav0 below `path` (io::OpenEuroc, stereo only).
StereoSequence LoadEuroc(const std::string& path);

/// The default options, or those of the YAML file named by FIELDSLAM_VISUAL_OPTIONS (top-level
/// keys of the `visual:` section), for trying settings without rebuilding.
VisualOdometryOptions DefaultOptions();

/// Runs a fresh odometry over the frames.
std::vector<VisualOdometryResult> Run(const StereoSequence& sequence,
                                      const VisualOdometryOptions& options = DefaultOptions());

/// Figures of an estimate against its reference (equal length, associated by index).
struct TrajectoryScore {
  double ape_rmse_m = 0.0;          ///< Translation APE RMSE after SE(3) Umeyama, m.
  double rpe_median_m = 0.0;        ///< Median per-frame relative translation error, m.
  double rpe_max_m = 0.0;           ///< Largest per-frame relative translation error, m.
  double rpe_rot_median_deg = 0.0;  ///< Median per-frame relative rotation error, deg.
  double path_length_m = 0.0;       ///< Reference path length, m.
};
TrajectoryScore Score(const std::vector<io::Pose34>& reference,
                      const std::vector<io::Pose34>& estimate);

/// The poses of results as 3x4 matrices.
std::vector<io::Pose34> Poses(const std::vector<VisualOdometryResult>& results);

}  // namespace fieldslam::frontends::visual::test
