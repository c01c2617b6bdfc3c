// LidarOdometry's timed path: scans with per-point time under the continuous-time deskew model
// or with an externally propagated sweep motion (lidar_odometry.hpp).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "frontends/lidar/lidar_odometry.hpp"
#include "frontends/lidar/sweep_registration.hpp"

namespace fieldslam::frontends::lidar {
namespace {

// A continuous-time fit whose inlier ratio falls this far below the rigid one left the basin.
constexpr double kWorseFitTolerance = 0.02;
// Scans closer than this many sweep durations follow each other without a gap.
constexpr double kContiguousGap = 1.5;
// First-scan rounds stop when the begin pose moves points by less than this over the range, m.
constexpr double kRoundTolerance_m = 1e-3;

// The external sweep motion is finite at the times DeskewWithMotion samples.
bool SweepMotionIsFinite(const SweepMotionFn& motion, double duration_s) {
  for (int k = 0; k <= 32; ++k) {
    const core::SE3 T = motion(duration_s * k / 32);
    if (!T.translation.allFinite() || !T.rotation.coeffs().allFinite()) return false;
  }
  return true;
}

// The largest displacement a pose change causes within `range_m` of the sensor, m.
double Shift(const core::SE3& a, const core::SE3& b, double range_m) {
  const core::Vector6d d = core::LogSE3(a.Inverse() * b);
  return d.head<3>().norm() + d.tail<3>().norm() * range_m;
}

}  // namespace

void LidarOdometry::KeepDeskew(std::vector<core::SE3> knots, double start_s, double end_s,
                               OdometryResult* result) const {
  if (!keep_deskew_ || !(end_s > start_s)) return;
  result->sweep_knots = std::move(knots);
  result->sweep_start_s = start_s;
  result->sweep_duration_s = end_s - start_s;
}

void LidarOdometry::ProcessTimed(const core::LidarScan& scan, PreprocessedScan clean, double dt,
                                 const MotionPrediction& prediction,
                                 const core::Vector6d& deskew_twist, OdometryResult* result) {
  const TimedPoints all{std::move(clean.points), std::move(clean.time_s)};
  const TimedPoints map_timed = VoxelDownsampleTimed(all, options_.map_input_voxel_m);
  const TimedPoints source_timed = VoxelDownsampleTimed(map_timed, options_.source_voxel_m);
  result->num_source = source_timed.points.size();
  if (prediction.T_stamp_at && !SweepMotionIsFinite(prediction.T_stamp_at, SweepDuration(all))) {
    // A broken propagation must not put NaN into the map: ignore it for this scan.
    logger_->Warn("lidar scan at " + std::to_string(scan.stamp_ns) +
                  " ns: the external sweep motion is not finite; ignored (continuous-time deskew)");
    MotionPrediction without = prediction;
    without.T_stamp_at = nullptr;
    PreprocessedScan again;
    again.points = all.points;
    again.time_s = all.time_s;
    ProcessTimed(scan, std::move(again), dt, without, deskew_twist, result);
    return;
  }
  if (!initialized_) {
    // Without an external sweep motion, the scan enters the map as measured and is
    // re-deskewed once the next scan's motion is known.
    result->status = ScanStatus::kFirst;
    result->T_map_scan = core::SE3();
    result->deskewed = static_cast<bool>(prediction.T_stamp_at);
    if (prediction.T_stamp_at) {
      // DeskewWithMotion holds returns before the stamp at it: the knots start there too.
      KeepDeskew(MotionKnots(prediction.T_stamp_at, SweepDuration(all)), 0.0, SweepDuration(all),
                 result);
      UpdateState(DeskewWithMotion(map_timed, prediction.T_stamp_at), scan.stamp_ns, result);
    } else {
      first_scan_ = scan;
      UpdateState(map_timed.points, scan.stamp_ns, result);
    }
    sweep_twist_.setZero();
    return;
  }
  result->deskewed = true;
  if (prediction.T_stamp_at) {
    const std::vector<Eigen::Vector3d> source =
        DeskewWithMotion(source_timed, prediction.T_stamp_at);
    RegisterAndRecover(source, result);
    // The first scan entered the map skewed: re-deskew it with the motion to this scan and
    // re-register, a few rounds (one left frame 1 at 79 mm on the accelerating courtyard of
    // deskew_test.cpp).
    for (int round = 0; first_scan_ && dt > 0.0 && round <= options_.deskew_iterations; ++round) {
      const core::SE3 before = result->T_map_scan;
      const core::SE3 predicted = result->T_map_predicted;
      RebuildFirstScanMap(core::LogSE3(last_pose_.Inverse() * result->T_map_scan) / dt);
      result->T_map_predicted = result->T_map_scan;
      RegisterAndRecover(source, result);
      result->T_map_predicted = predicted;
      if (Shift(before, result->T_map_scan, options_.preprocess.max_range_m) < kRoundTolerance_m) {
        break;
      }
    }
    first_scan_.reset();
    KeepDeskew(MotionKnots(prediction.T_stamp_at, SweepDuration(all)), 0.0, SweepDuration(all),
               result);
    UpdateState(DeskewWithMotion(map_timed, prediction.T_stamp_at), scan.stamp_ns, result);
    const double duration = SweepDuration(map_timed);
    sweep_twist_ = duration > 0.0
                       ? core::Vector6d(core::LogSE3(prediction.T_stamp_at(duration)) / duration)
                       : twist_;
    return;
  }
  // Rigid registration with the predicted deskew first (robust start, re-localization), then
  // the sweep's own motion from there. A final fit well below the recent scans' is retried from
  // the recoveries (the prediction can be far off when a fast turn starts).
  const OdometryResult before = *result;
  SweepAttempt attempt = RegisterRigidThenSweep(map_timed, source_timed, dt, prediction,
                                                deskew_twist, Recovery::kWhenPoor, result);
  if (!first_scan_ && options_.relocalizer.enabled && monitor_.Dropped(result->fit)) {
    OdometryResult retry = before;
    const SweepAttempt again = RegisterRigidThenSweep(map_timed, source_timed, dt, prediction,
                                                      deskew_twist, Recovery::kAlways, &retry);
    if (retry.fit.inlier_ratio > result->fit.inlier_ratio) {
      *result = std::move(retry);
      attempt = again;
    }
  }
  const core::Vector6d& sweep_twist = attempt.sweep_twist;
  const bool accepted = attempt.accepted;
  if (first_scan_) {
    if (!accepted) {
      ReplaceFirstScan(dt, DeskewWithTwist(source_timed, deskew_twist), result);
    } else {
      // The map holds the first scan deskewed with the motion of the last round's start; bring
      // it to the final one.
      RebuildFirstScanMap(core::LogSE3(last_pose_.Inverse() * result->T_map_scan) / dt);
    }
    first_scan_.reset();
  }
  const double first =
      all.time_s.empty() ? 0.0 : *std::min_element(all.time_s.begin(), all.time_s.end());
  KeepDeskew(TwistKnots(sweep_twist, first, SweepDuration(all)), first, SweepDuration(all), result);
  UpdateState(DeskewWithTwist(map_timed, sweep_twist), scan.stamp_ns, result);
  sweep_twist_ = accepted ? sweep_twist : twist_;
}

LidarOdometry::SweepAttempt LidarOdometry::RegisterRigidThenSweep(
    const TimedPoints& map_timed, const TimedPoints& source_timed, double dt,
    const MotionPrediction& prediction, const core::Vector6d& deskew_twist, Recovery recovery,
    OdometryResult* result) {
  RegisterAndRecover(DeskewWithTwist(source_timed, deskew_twist), result, recovery);
  // The begin pose is tied to the prediction (the last sweep's end) when there is one: not for
  // the scan after the first (no motion known) nor after a re-localization.
  // Nor when scans are not contiguous (a 10 Hz sensor kept at 2 Hz): the last sweep's end is
  // then not this one's begin, and extrapolating across the gap is a biased prior.
  // The sweep's displacement is tied to the mean velocity since the last scan: without it the
  // begin/end difference is held by the returns alone (a flat valley: across a gap, a map that
  // does not yet cover what a fast turn brings into view moved it by 10 cm,
  // sim_fast_turn_test.cpp; at 10 Hz it jittered by centimetres while accelerating). Not for
  // the scan after the first, which re-deskews the first scan with its own motion.
  const bool predicted = prediction.T_previous_current.has_value() || velocity_known_;
  const bool contiguous = dt <= kContiguousGap * SweepDuration(map_timed);
  SweepPrior prior;
  if (result->status == ScanStatus::kTracked && predicted && contiguous) {
    prior.T_map_begin = result->T_map_predicted;
    prior.begin_weight = options_.deskew_begin_weight;
  }
  if (dt > 0.0 && (!contiguous || !first_scan_)) {
    prior.previous_position = last_pose_.translation;
    prior.interval_ratio = SweepDuration(map_timed) / dt;
    prior.velocity_weight =
        contiguous ? options_.deskew_velocity_weight : options_.deskew_gap_velocity_weight;
  }
  SweepAttempt attempt;
  attempt.sweep_twist = deskew_twist;
  // A recovered pose says the predicted motion was wrong: the sweep's motion starts from the
  // one the recovered pose implies instead.
  if (result->status == ScanStatus::kRecovered && dt > 0.0) {
    attempt.sweep_twist = core::LogSE3(last_pose_.Inverse() * result->T_map_scan) / dt;
  }
  // Also after a poor rigid fit: a fast turn skews the sweep beyond what any rigid pose fits,
  // and the sweep's own motion is then the recovery (accepted only with a good fit).
  const bool was_poor = result->status == ScanStatus::kPoorFit;
  // The first scan is re-deskewed with the motion to this scan (its sweep spans that
  // interval), which changes the map, so a few rounds.
  const TimedPoints sweep_source = options_.sweep_voxel_m <= options_.map_input_voxel_m
                                       ? map_timed
                                       : VoxelDownsampleTimed(map_timed, options_.sweep_voxel_m);
  const int rounds = first_scan_ && dt > 0.0 ? options_.deskew_iterations + 1 : 1;
  for (int round = 0; round < rounds; ++round) {
    const core::SE3 before = result->T_map_scan;
    if (first_scan_ && dt > 0.0) {
      RebuildFirstScanMap(core::LogSE3(last_pose_.Inverse() * result->T_map_scan) / dt);
    }
    if (!RegisterSweep(sweep_source, source_timed, attempt.sweep_twist, prior, result,
                       &attempt.sweep_twist))
      break;
    attempt.accepted = true;
    if (Shift(before, result->T_map_scan, options_.preprocess.max_range_m) < kRoundTolerance_m) {
      break;
    }
  }
  if (attempt.accepted && was_poor) {
    result->status = ScanStatus::kRecovered;
    const std::string how = "recovered by the sweep's own motion (inlier ratio " +
                            std::to_string(result->fit.inlier_ratio) + ")";
    result->note += "; " + how;
    logger_->Warn("lidar scan at " + std::to_string(result->stamp_ns) + " ns: " + how);
  }
  return attempt;
}

bool LidarOdometry::RegisterSweep(const TimedPoints& source, const TimedPoints& checked,
                                  const core::Vector6d& twist, const SweepPrior& prior,
                                  OdometryResult* result, core::Vector6d* sweep_twist) {
  const VoxelHashMap& map = local_map_.voxels();
  const IcpRadii radii{3.0 * result->sigma_m, result->sigma_m};
  const IcpRadii information_radii{std::min(radii.max_correspondence_m, map.voxel_size()),
                                   radii.kernel_m};
  const double duration = SweepDuration(source);
  const core::SE3 begin = result->T_map_scan;
  // Coarse to fine: the registered points first (few, cheap), then the sweep's points.
  SweepRegistrationResult ct =
      AlignSweepToMap(checked, map, begin, begin * core::ExpSE3(twist * duration), radii,
                      options_.registration, prior);
  if (source.points.size() > checked.points.size()) {
    const int coarse_iterations = ct.iterations;
    ct = AlignSweepToMap(source, map, ct.T_map_begin, ct.T_map_end, radii, options_.registration,
                         prior);
    ct.iterations += coarse_iterations;
  }
  const core::Vector6d xi = ct.Twist();
  if (!xi.allFinite() || !ct.T_map_begin.translation.allFinite() || ct.inliers == 0) return false;
  // The reported registration: the begin pose, with the information and the fit of the
  // registered points (`checked`, as in the rigid path) deskewed by the sweep's motion, so the
  // Hessian keeps the meaning and the scale of registration.hpp: the begin pose, the
  // intra-sweep motion held fixed.
  const std::vector<Eigen::Vector3d> deskewed = DeskewWithTwist(checked, xi);
  RegistrationResult reg;
  reg.T_target_source = ct.T_map_begin;
  reg.converged = ct.converged;
  reg.iterations = ct.iterations;
  reg.inliers = ct.inliers;
  reg.num_source = source.points.size();
  reg.inlier_ratio = static_cast<double>(ct.inliers) /
                     static_cast<double>(std::max<std::size_t>(1, source.points.size()));
  reg.rms_residual_m = ct.rms_residual_m;
  FitQuality fit;
  ComputeInformation(deskewed, map, information_radii, options_.registration, &reg,
                     options_.relocalizer.fit_radius_m, &fit);
  if (fit.inlier_ratio < options_.relocalizer.min_inlier_ratio ||
      fit.inlier_ratio < result->fit.inlier_ratio - kWorseFitTolerance) {
    std::ostringstream s;
    s << "lidar scan at " << result->stamp_ns << " ns: continuous-time fit worse than the rigid "
      << "one (inlier ratio " << fit.inlier_ratio << " vs " << result->fit.inlier_ratio
      << "); kept the rigid registration";
    logger_->Warn(s.str());
    return false;
  }
  result->registration = reg;
  result->T_map_scan = reg.T_target_source;
  result->fit = fit;
  *sweep_twist = xi;
  return true;
}

}  // namespace fieldslam::frontends::lidar
