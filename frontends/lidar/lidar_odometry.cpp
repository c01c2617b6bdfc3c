#include "frontends/lidar/lidar_odometry.hpp"

#include <cmath>
#include <sstream>

#include "frontends/lidar/voxel_downsample.hpp"

namespace fieldslam::frontends::lidar {
namespace {

int ArenaThreads(int num_threads) {
  return num_threads > 0 ? num_threads : tbb::task_arena::automatic;
}

std::string Describe(const core::LidarScan& scan) {
  std::ostringstream s;
  s << "lidar scan at " << scan.stamp_ns << " ns";
  if (!scan.source.empty()) s << " (" << scan.source << ")";
  return s.str();
}

}  // namespace

const char* ToString(ScanStatus status) {
  switch (status) {
    case ScanStatus::kFirst:
      return "first";
    case ScanStatus::kTracked:
      return "tracked";
    case ScanStatus::kRecovered:
      return "recovered";
    case ScanStatus::kPoorFit:
      return "poor_fit";
    case ScanStatus::kSkipped:
      return "skipped";
  }
  return "unknown";
}

LidarOdometry::LidarOdometry(const LidarOdometryOptions& options, core::LoggerPtr logger)
    : options_(options),
      logger_(logger ? std::move(logger) : core::NullLogger()),
      arena_(ArenaThreads(options.num_threads)),
      local_map_(options.map),
      threshold_(options.threshold, options.preprocess.max_range_m),
      keyframes_(options.keyframe),
      monitor_(options.relocalizer.suspect_inlier_drop),
      stop_on_cycle_(options.registration.stop_on_cycle) {}

void LidarOdometry::Reset() {
  local_map_.Clear();
  threshold_ = AdaptiveThreshold(options_.threshold, options_.preprocess.max_range_m);
  initialized_ = false;
  velocity_known_ = false;
  last_pose_ = core::SE3();
  twist_.setZero();
  sweep_twist_.setZero();
  keyframe_id_ = -1;
  first_scan_.reset();
  monitor_.Clear();
  previous_points_.clear();
}

OdometryResult LidarOdometry::RegisterScan(const core::LidarScan& scan,
                                           const std::optional<core::SE3>& T_previous_current) {
  MotionPrediction prediction;
  prediction.T_previous_current = T_previous_current;
  return RegisterScan(scan, prediction);
}

OdometryResult LidarOdometry::RegisterScan(const core::LidarScan& scan,
                                           const MotionPrediction& prediction) {
  OdometryResult result;
  arena_.execute([&] { result = Process(scan, prediction); });
  return result;
}

void LidarOdometry::Skip(const std::string& note, OdometryResult* result) {
  result->status = ScanStatus::kSkipped;
  result->note = note;
  logger_->Warn(note);
}

bool LidarOdometry::CheckStamp(const core::LidarScan& scan, OdometryResult* result) {
  if (!initialized_) return true;
  if (scan.stamp_ns <= last_stamp_ns_) {
    Skip(Describe(scan) + ": stamp not after the last scan (" + std::to_string(last_stamp_ns_) +
             " ns), duplicated or out of order; skipped",
         result);
    result->T_map_scan = last_pose_;
    return false;
  }
  const double dt = core::ToSeconds(scan.stamp_ns - last_stamp_ns_);
  if (dt > options_.max_gap_s) {
    std::ostringstream s;
    s << Describe(scan) << ": " << dt << " s since the last scan; bridging with the prediction";
    result->note = s.str();
    logger_->Warn(result->note);
  }
  return true;
}

OdometryResult LidarOdometry::Process(const core::LidarScan& scan,
                                      const MotionPrediction& prediction) {
  const std::optional<core::SE3>& prior = prediction.T_previous_current;
  external_prediction_ = prior.has_value() || static_cast<bool>(prediction.T_stamp_at);
  // Own predictions only: with an IMU's the registrations of a degenerate scene (the canal)
  // depend on where a cycle is cut, and the estimator's result with them.
  options_.registration.stop_on_cycle = stop_on_cycle_ && !external_prediction_;
  OdometryResult result;
  result.stamp_ns = scan.stamp_ns;
  result.num_input = scan.points.size();
  if (!CheckStamp(scan, &result)) return result;

  const bool can_deskew = options_.preprocess.deskew && scan.has_point_time;
  const bool timed =
      can_deskew && (prediction.T_stamp_at || options_.deskew_model == "continuous_time");
  // Predict: the external motion or constant body velocity over dt (continuous time: the last
  // sweep's own velocity, i.e. its begin pose extrapolated from the last sweep's end).
  const double dt = initialized_ ? core::ToSeconds(scan.stamp_ns - last_stamp_ns_) : 0.0;
  const core::Vector6d velocity = timed ? sweep_twist_ : twist_;
  const core::SE3 delta = prior ? *prior : core::ExpSE3(velocity * dt);
  const core::Vector6d deskew_twist =
      (prior && dt > 0.0) ? core::Vector6d(core::LogSE3(*prior) / dt) : velocity;
  result.T_map_predicted = last_pose_ * delta;
  result.T_map_scan = result.T_map_predicted;

  if (options_.preprocess.deskew && !scan.has_point_time && !warned_no_point_time_) {
    warned_no_point_time_ = true;
    logger_->Warn(Describe(scan) + ": no per-point time; deskewing is off for such scans");
  }
  PreprocessedScan clean =
      Preprocess(scan, options_.preprocess,
                 timed ? std::optional<core::Vector6d>() : std::optional(deskew_twist));
  result.num_kept = clean.points.size();
  result.deskewed = clean.deskewed;
  if (clean.num_non_finite > 0) {
    logger_->Warn(Describe(scan) + ": dropped " + std::to_string(clean.num_non_finite) +
                  " non-finite points");
  }
  if (clean.points.size() < static_cast<std::size_t>(options_.min_points)) {
    Skip(Describe(scan) + ": " + std::to_string(clean.points.size()) + " usable of " +
             std::to_string(clean.num_input) + " points (" +
             std::to_string(clean.num_out_of_range) + " out of range, " +
             std::to_string(clean.num_non_finite) + " non-finite); skipped",
         &result);
    return result;
  }
  if (timed) {
    ProcessTimed(scan, std::move(clean), dt, prediction, deskew_twist, &result);
    return result;
  }
  std::vector<Eigen::Vector3d> map_points =
      VoxelDownsample(clean.points, options_.map_input_voxel_m);
  std::vector<Eigen::Vector3d> source = VoxelDownsample(map_points, options_.source_voxel_m);
  result.num_source = source.size();

  core::Vector6d used = deskew_twist;   // the twist the kept points are deskewed with
  double sweep_s = 0.0, first_s = 0.0;  // latest and earliest per-point time, s
  for (const auto& p : scan.points) {
    sweep_s = std::max(sweep_s, 1e-9 * p.time_offset_ns);
    first_s = std::min(first_s, 1e-9 * p.time_offset_ns);
  }
  if (!initialized_) {
    result.status = ScanStatus::kFirst;
    result.T_map_scan = core::SE3();
    if (can_deskew) first_scan_ = scan;
  } else {
    RegisterAndRecover(source, &result);
    // Constant velocity lags behind accelerations: re-deskew with the motion just estimated
    // while it moves the points by more than the tolerance over the sweep.
    const core::SE3 prediction = result.T_map_predicted;
    for (int i = 0; i < options_.deskew_iterations && can_deskew && !prior && dt > 0.0; ++i) {
      const core::Vector6d estimated = core::LogSE3(last_pose_.Inverse() * result.T_map_scan) / dt;
      const core::Vector6d change = estimated - used;
      const double shift_m =
          (change.head<3>().norm() + change.tail<3>().norm() * options_.preprocess.max_range_m) *
          sweep_s;
      if (shift_m < options_.deskew_tolerance_m) break;
      used = estimated;
      clean = Preprocess(scan, options_.preprocess, used);
      result.deskewed = clean.deskewed;
      map_points = VoxelDownsample(clean.points, options_.map_input_voxel_m);
      source = VoxelDownsample(map_points, options_.source_voxel_m);
      result.T_map_predicted = result.T_map_scan;
      RegisterAndRecover(source, &result);
    }
    result.T_map_predicted = prediction;
    if (first_scan_) ReplaceFirstScan(dt, source, &result);
  }
  if (clean.deskewed) KeepDeskew(TwistKnots(used, first_s, sweep_s), first_s, sweep_s, &result);
  UpdateState(map_points, scan.stamp_ns, &result);
  sweep_twist_ = twist_;
  return result;
}

void LidarOdometry::ReplaceFirstScan(double dt, const std::vector<Eigen::Vector3d>& source,
                                     OdometryResult* result) {
  // The first scan entered the map without deskewing (no motion was known); now it is.
  RebuildFirstScanMap(core::LogSE3(last_pose_.Inverse() * result->T_map_scan) / dt);
  first_scan_.reset();
  const core::SE3 prediction = result->T_map_predicted;
  result->T_map_predicted = result->T_map_scan;
  RegisterAndRecover(source, result);
  result->T_map_predicted = prediction;
}

void LidarOdometry::RebuildFirstScanMap(const core::Vector6d& twist) {
  const PreprocessedScan clean = Preprocess(*first_scan_, options_.preprocess, twist);
  local_map_.Clear();
  local_map_.AddKeyframe(keyframe_id_, last_pose_);
  local_map_.Integrate(VoxelDownsample(clean.points, options_.map_input_voxel_m), last_pose_);
}

void LidarOdometry::UpdateState(const std::vector<Eigen::Vector3d>& map_points,
                                std::int64_t stamp_ns, OdometryResult* result) {
  if (initialized_ && options_.max_correction_m > 0.0) {
    const double moved =
        (result->T_map_scan.translation - result->T_map_predicted.translation).norm();
    if (!(moved <= options_.max_correction_m)) {
      std::ostringstream s;
      s << "lidar scan at " << stamp_ns << " ns: the registration moved the pose " << moved
        << " m from the prediction (lidar.max_correction_m = " << options_.max_correction_m
        << "); rejected, the prediction is kept (tracking failure)";
      result->note = s.str();
      logger_->Warn(result->note);
      result->T_map_scan = result->T_map_predicted;
      result->status = ScanStatus::kPoorFit;
      // The registration's information described the rejected pose, not the kept one.
      result->registration.hessian.setZero();
    }
  }
  if (keep_points_) result->points = map_points;
  FlagSuspect(result);
  // A fit that stayed poor after every recovery keeps the prediction (its pose is a guess
  // with no information), and neither moves the velocity nor enters the map: a scan from
  // elsewhere would pull the scans after it.
  // With an external prediction (an IMU) the estimator weighs the registration itself.
  const bool poor = initialized_ && result->status == ScanStatus::kPoorFit && !external_prediction_;
  if (poor) {
    result->T_map_scan = result->T_map_predicted;
    result->registration.hessian.setZero();
  }
  if (!poor) previous_points_.assign(map_points.begin(), map_points.end());
  const core::SE3& pose = result->T_map_scan;
  if (initialized_ && !poor) {
    // A re-localized scan says nothing about the prediction error of normal tracking.
    if (result->status == ScanStatus::kTracked) {
      threshold_.Update(result->T_map_predicted.Inverse() * pose);
    }
    const double dt = core::ToSeconds(stamp_ns - last_stamp_ns_);
    twist_ = core::LogSE3(last_pose_.Inverse() * pose) / dt;
    velocity_known_ = true;
  }
  const core::SE3* keyframe_pose = local_map_.KeyframePose(keyframe_id_);
  const core::SE3 T_keyframe_scan =
      keyframe_pose != nullptr ? keyframe_pose->Inverse() * pose : core::SE3();
  if (keyframe_pose == nullptr ||
      keyframes_.IsKeyframe(T_keyframe_scan, stamp_ns - keyframe_stamp_ns_)) {
    ++keyframe_id_;
    keyframe_stamp_ns_ = stamp_ns;
    local_map_.AddKeyframe(keyframe_id_, pose);
    result->is_keyframe = true;
    result->T_keyframe_scan = core::SE3();
  } else {
    result->T_keyframe_scan = T_keyframe_scan;
  }
  result->keyframe_id = keyframe_id_;
  if (!poor) local_map_.Integrate(map_points, pose);
  local_map_.RemoveFarFrom(pose.translation);
  last_pose_ = pose;
  last_stamp_ns_ = stamp_ns;
  initialized_ = true;
}

void LidarOdometry::UpdateKeyframePoses(const std::map<std::int64_t, core::SE3>& T_map_keyframe) {
  // The pose moves with its keyframe.
  const core::SE3* current = local_map_.KeyframePose(keyframe_id_);
  const auto it = T_map_keyframe.find(keyframe_id_);
  const core::SE3 last = current != nullptr && it != T_map_keyframe.end()
                             ? it->second * (current->Inverse() * last_pose_)
                             : last_pose_;
  UpdateKeyframePoses(T_map_keyframe, last);
}

void LidarOdometry::UpdateKeyframePoses(const std::map<std::int64_t, core::SE3>& T_map_keyframe,
                                        const core::SE3& T_map_last) {
  arena_.execute([&] { local_map_.UpdatePoses(T_map_keyframe); });
  last_pose_ = T_map_last;
}

}  // namespace fieldslam::frontends::lidar
