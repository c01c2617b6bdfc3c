#include "test/frontends/visual/visual_test_support.hpp"

#include <cstdlib>
#include <variant>

#include "eval/alignment.hpp"
#include "eval/metrics.hpp"
#include "io/euroc_source.hpp"
#include "io/kitti_source.hpp"

namespace fieldslam::frontends::visual::test {
namespace {

void Collect(io::MeasurementSource& source, StereoSequence* out) {
  while (auto m = source.Next()) {
    if (const auto* f = std::get_if<std::shared_ptr<const core::StereoFrame>>(&*m)) {
      out->frames.push_back(**f);
    }
  }
}

}  // namespace

core::StereoCalibration SmallRig() {
  core::StereoCalibration c;
  c.left.fx = c.left.fy = 300.0;
  c.left.cx = 160.0;
  c.left.cy = 120.0;
  c.left.width = 320;
  c.left.height = 240;
  c.right = c.left;
  c.rectified = true;
  c.T_left_right.translation = Eigen::Vector3d(0.1, 0.0, 0.0);
  return c;
}

StereoSequence LoadKitti(const std::string& path, const std::string& sequence) {
  StereoSequence out;
  const io::KittiLayout layout = io::FindKittiLayout(path, sequence);
  io::KittiSourceOptions options;
  options.sequence = sequence;
  options.lidar = false;
  auto source = io::OpenKitti(path, options);
  Collect(*source, &out);
  const int w = out.frames.empty() ? 0 : out.frames.front().left.width;
  const int h = out.frames.empty() ? 0 : out.frames.front().left.height;
  out.calibration = *io::ToRigCalibration(io::ReadKittiCalibration(layout.calib_path), w, h).stereo;
  return out;
}

StereoSequence LoadEuroc(const std::string& path) {
  StereoSequence out;
  io::EurocSourceOptions options;
  options.imu = false;
  auto source = io::OpenEuroc(path, options);
  Collect(*source, &out);
  out.calibration = *io::ReadEurocCalibration(io::FindEurocLayout(path)).stereo;
  return out;
}

VisualOdometryOptions DefaultOptions() {
  const char* path = std::getenv("FIELDSLAM_VISUAL_OPTIONS");
  if (path == nullptr || *path == '\0') return {};
  return core::LoadConfigFile<VisualOdometryOptions>(path);
}

std::vector<VisualOdometryResult> Run(const StereoSequence& sequence,
                                      const VisualOdometryOptions& options) {
  StereoOdometry odometry(sequence.calibration, options);
  std::vector<VisualOdometryResult> results;
  for (const auto& frame : sequence.frames) results.push_back(odometry.Track(frame));
  return results;
}

std::vector<io::Pose34> Poses(const std::vector<VisualOdometryResult>& results) {
  std::vector<io::Pose34> poses;
  for (const auto& r : results) poses.push_back(r.T_world_camera.Matrix3x4());
  return poses;
}

TrajectoryScore Score(const std::vector<io::Pose34>& reference,
                      const std::vector<io::Pose34>& estimate) {
  TrajectoryScore s;
  eval::AlignmentOptions align;
  align.mode = eval::AlignmentMode::kSE3;
  const auto aligned =
      eval::ApplyAlignment(eval::EstimateAlignment(reference, estimate, align), estimate);
  s.ape_rmse_m =
      eval::ComputeStatistics(eval::ApeErrors(reference, aligned, eval::PoseRelation::kTranslation))
          .rmse;
  eval::RpeOptions rpe;
  const auto pairs = eval::RpePairs(estimate, rpe);
  const auto trans = eval::ComputeStatistics(
      eval::RpeErrors(reference, estimate, pairs, eval::PoseRelation::kTranslation));
  s.rpe_median_m = trans.median;
  s.rpe_max_m = trans.max;
  s.rpe_rot_median_deg = eval::ComputeStatistics(eval::RpeErrors(reference, estimate, pairs,
                                                                 eval::PoseRelation::kAngleDeg))
                             .median;
  const auto dist = eval::AccumulatedDistances(reference);
  s.path_length_m = dist.empty() ? 0.0 : dist.back();
  return s;
}

}  // namespace fieldslam::frontends::visual::test
