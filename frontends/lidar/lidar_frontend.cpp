#include "frontends/lidar/lidar_frontend.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <sstream>

#include "core/units.hpp"

namespace fieldslam::frontends::lidar {

namespace {

/// Information of a right perturbation mapped through delta_b = Ad delta_l (tangent (rho,
/// phi)): Ad^-T M Ad^-1, Ad = [R, [t]x R; 0, R] of T_body_lidar (rotation and lever arm).
core::Matrix6d ToBody(const core::Matrix6d& M, const core::SE3& T_body_lidar) {
  const Eigen::Matrix3d R = T_body_lidar.rotation.toRotationMatrix();
  core::Matrix6d Ad = core::Matrix6d::Zero();
  Ad.topLeftCorner<3, 3>() = R;
  Ad.topRightCorner<3, 3>() = core::Hat(T_body_lidar.translation) * R;
  Ad.bottomRightCorner<3, 3>() = R;
  const core::Matrix6d Ad_inv = Ad.inverse();
  return Ad_inv.transpose() * M * Ad_inv;
}

/// Keeps only the components of `info` (tangent (rho, phi) of the scan) along the
/// well-constrained 6x6 modes of the degeneracy report, the ones ICP solved; along the others
/// (held at the prediction) only the configured weak floor.
core::Matrix6d ProjectWellConstrained(const core::Matrix6d& info, const DegeneracyReport& d,
                                      const LidarFrontendOptions& o) {
  return ProjectOntoModes(info, d.modes, d.well_constrained, o.degenerate_translation_sigma_m,
                          core::DegToRad(o.degenerate_rotation_sigma_deg));
}

/// With the map following the optimized poses, every scan starts a keyframe of the local map
/// (its own chunk), so each scan's points move with that scan's optimized pose: a chunk spanning
/// several scans moves rigidly with the first one's (on the canal, 1.24 m RMS along it against
/// 0.10 m with a chunk per scan, test/frontends/lidar/sim_canal_test.cpp).
LidarOdometryOptions WithMapChunkPerScan(LidarOdometryOptions o, bool map_from_optimized) {
  if (map_from_optimized) o.keyframe.max_interval_s = 1e-6;
  return o;
}

}  // namespace

LidarFrontend::LidarFrontend(const LidarOdometryOptions& odometry,
                             const LidarFrontendOptions& options, const core::SE3& T_body_lidar,
                             core::LoggerPtr logger)
    : odometry_(WithMapChunkPerScan(odometry, options.map_from_optimized), std::move(logger)),
      options_(options),
      T_body_lidar_(T_body_lidar),
      deskew_enabled_(odometry.preprocess.deskew),
      loop_(options.loop_closure, options.point_sigma_m),
      loop_guard_(options.loop_closure.place_recognition.guard) {
  loop_.SetDriftBound(
      [this](core::Timestamp a, core::Timestamp b) { return loop_guard_.MaxDriftM(a, b); });
  odometry_.set_keep_points(options.loop_closure.enabled || options.map_scans);
}

LidarFrontend::~LidarFrontend() {
  // An attempt still running reads loop_ and writes loop_result_: it ends before they go.
  try {
    loop_task_->wait();
  } catch (...) {
    // Its result (or failure) has nobody left to go to.
  }
}

void LidarFrontend::Consume(const core::Measurement& m, EstimatorContext& ctx) {
  if (const auto* fix = std::get_if<core::GnssFix>(&m);
      fix != nullptr && localizer_ && !track_.start())
    track_.ConsumeFix(*fix);
  const auto* scan_ptr = std::get_if<std::shared_ptr<const core::LidarScan>>(&m);
  // A held scan goes once a measurement past its sweep's end arrived (the IMU samples up to
  // there are in: the estimator feeds every frontend in stamp order) or the next scan came.
  if (held_ && (scan_ptr != nullptr || core::StampOf(m) > held_->sweep_end_ns)) Release(ctx);
  if (scan_ptr == nullptr || *scan_ptr == nullptr) return;
  const core::LidarScan& scan = **scan_ptr;
  counts_.Add("scans");
  std::optional<core::SE3> prediction;
  if (options_.use_imu_prediction && ctx.GravityAligned() && last_stamp_) {
    const auto a = ctx.PredictState(*last_stamp_);
    const auto b = ctx.PredictState(scan.stamp_ns);
    if (a && b) {
      const core::SE3 T_body = a->T_world_body.Inverse() * b->T_world_body;
      prediction = T_body_lidar_.Inverse() * T_body * T_body_lidar_;
    }
  }
  double sweep_s = 0.0;
  if (scan.has_point_time) {
    for (const auto& p : scan.points) sweep_s = std::max(sweep_s, 1e-9 * p.time_offset_ns);
  }
  if (ShouldHold(scan, sweep_s, ctx)) {
    Held h;
    h.scan = *scan_ptr;
    h.T_previous_current = prediction;
    h.sweep_s = sweep_s;
    h.sweep_end_ns = scan.stamp_ns + core::FromSeconds(sweep_s);
    held_ = std::move(h);
    // The keyframe now: the IMU interval must end at the stamp before later samples go in.
    ctx.ProposeKeyframe(scan.stamp_ns);
    return;
  }
  MotionPrediction p;
  p.T_previous_current = prediction;
  Register(*scan_ptr, p, /*propose=*/true, ctx);
}

bool LidarFrontend::ShouldHold(const core::LidarScan& scan, double sweep_s, EstimatorContext& ctx) {
  if (!options_.imu_deskew || !deskew_enabled_ || !scan.has_point_time || sweep_s <= 0.0)
    return false;
  if (!ctx.GravityAligned() || !ctx.PredictState(scan.stamp_ns)) return false;
  if (sweep_s > options_.imu_deskew_max_sweep_s) {
    if (!warned_long_sweep_) {
      warned_long_sweep_ = true;
      std::ostringstream s;
      s << "lidar: scan at t=" << core::FormatSeconds(scan.stamp_ns) << " s spans " << sweep_s
        << " s of per-point time, more than imu_deskew_max_sweep_s = "
        << options_.imu_deskew_max_sweep_s
        << " s; such scans are deskewed with lidar.deskew_model, not the IMU";
      ctx.log().Warn(s.str());
    }
    counts_.Add("imu_deskew_long_sweeps");
    return false;
  }
  return true;
}

SweepMotionFn LidarFrontend::ImuSweepMotion(const core::LidarScan& scan, double sweep_s,
                                            EstimatorContext& ctx) const {
  // Sampled once per knot here (a propagation re-integrates the interval's samples), then
  // interpolated: LidarOdometry queries the motion a few tens of times per scan.
  constexpr int kKnots = 32;
  const auto begin = ctx.PredictState(scan.stamp_ns);
  if (!begin) return nullptr;
  const core::SE3 T_begin_inv = begin->T_world_body.Inverse();
  const core::SE3 T_lidar_body = T_body_lidar_.Inverse();
  std::vector<core::SE3> knots;
  knots.reserve(kKnots + 1);
  for (int k = 0; k <= kKnots; ++k) {
    const auto s = ctx.PredictState(scan.stamp_ns + core::FromSeconds(sweep_s * k / kKnots));
    if (!s) return nullptr;
    const core::SE3 T = T_lidar_body * (T_begin_inv * s->T_world_body) * T_body_lidar_;
    if (!T.translation.allFinite() || !T.rotation.coeffs().allFinite()) return nullptr;
    knots.push_back(T);
  }
  return [knots = std::move(knots), sweep_s](double t_s) {
    return core::InterpolateKnots(knots, t_s / sweep_s);
  };
}

void LidarFrontend::Release(EstimatorContext& ctx) {
  const Held h = std::move(*held_);
  held_.reset();
  MotionPrediction p;
  p.T_previous_current = h.T_previous_current;
  p.T_stamp_at = ImuSweepMotion(*h.scan, h.sweep_s, ctx);
  if (p.T_stamp_at) {
    counts_.Add("imu_deskewed");
  } else {
    counts_.Add("imu_deskew_unavailable");
    if (!warned_no_imu_motion_) {
      warned_no_imu_motion_ = true;
      ctx.log().Warn("lidar: no IMU propagation over the sweep of the scan at t=" +
                     core::FormatSeconds(h.scan->stamp_ns) +
                     " s; deskewed with lidar.deskew_model instead");
    }
  }
  Register(h.scan, p, /*propose=*/false, ctx);
}

void LidarFrontend::Finish(EstimatorContext& ctx) {
  if (held_) Release(ctx);
  EmitReady(ctx);
  // A background closure still running goes to the final batch.
  if (loop_pending_) DeliverPending(ctx);
}

void LidarFrontend::Register(const std::shared_ptr<const core::LidarScan>& scan_ptr,
                             const MotionPrediction& prediction, bool propose,
                             EstimatorContext& ctx) {
  const core::LidarScan& scan = *scan_ptr;
  odometry_.set_keep_deskew(ctx.WantsKeyframeData());
  OdometryResult r = odometry_.RegisterScan(scan, prediction);
  LogScan(r, ctx);
  if (r.status == ScanStatus::kSkipped) {
    counts_.Add("skipped");
    EmitReady(ctx);
    return;
  }
  if (r.status == ScanStatus::kPoorFit) counts_.Add("poor_fits");
  if (r.status == ScanStatus::kRecovered) counts_.Add("recovered");
  if (r.suspect) {
    // The stamps of the first and last suspect scan, so that diagnostics.json points at them.
    if (!counts_.Has("suspect_scans"))
      counts_.Set("first_suspect_t_s", core::ToSeconds(r.stamp_ns));
    counts_.Add("suspect_scans");
    counts_.Set("last_suspect_t_s", core::ToSeconds(r.stamp_ns));
  }
  last_stamp_ = scan.stamp_ns;
  Frame f;
  f.T_odom_body = T_body_lidar_ * r.T_map_scan * T_body_lidar_.Inverse();
  // Degenerate: a mode held at the prediction (the first scan, registered against nothing, is
  // not: it hands no relative pose).
  const bool degenerate =
      r.status != ScanStatus::kFirst && r.registration.degeneracy.degenerate_modes;
  // Logged with hysteresis: a degenerate stretch starts at its first degenerate scan and ends
  // after kWellConstrainedStreak well-constrained scans in a row (on a canal single scans flip
  // back and forth, which would log every other scan); the scan that ends it is the stretch's
  // last (counted in the log's stretch and in scans_in_degenerate_stretches).
  well_constrained_streak_ = degenerate ? 0 : well_constrained_streak_ + 1;
  if (degenerate && !was_degenerate_) {
    ctx.log().Warn("lidar: scan at t=" + core::FormatSeconds(scan.stamp_ns) +
                   " s is degenerate; the LiDAR constrains only its well-constrained directions");
    was_degenerate_ = true;
    stretch_scans_ = stretch_degenerate_ = 0;
  }
  const bool in_stretch = was_degenerate_;
  if (was_degenerate_) {
    ++stretch_scans_;
    if (degenerate) ++stretch_degenerate_;
    if (well_constrained_streak_ >= LidarFrontendOptions::kWellConstrainedStreak) {
      ctx.log().Warn("lidar: scan at t=" + core::FormatSeconds(scan.stamp_ns) +
                     " s: well constrained again (" + std::to_string(stretch_degenerate_) +
                     " of the " + std::to_string(stretch_scans_) +
                     " scans since the stretch began were degenerate)");
      was_degenerate_ = false;
    }
  }
  if (degenerate) counts_.Add("degenerate_scans");
  // Hessian tangent: (rho, phi) in the LiDAR frame -> the body frame (with the lever arm).
  // Inside a degenerate stretch the solved modes' errors are correlated from scan to scan too
  // (on the simulated canal the relative yaw's errors share their sign over stretches): less
  // information there (docs/LIDAR_CANAL.md).
  const double inflation =
      in_stretch ? options_.degenerate_information_inflation : options_.information_inflation;
  if (in_stretch) counts_.Add("scans_in_degenerate_stretches");
  const core::Matrix6d H =
      r.registration.hessian / (options_.point_sigma_m * options_.point_sigma_m * inflation);
  f.information =
      ToBody(ProjectWellConstrained(H, r.registration.degeneracy, options_), T_body_lidar_);
  if (r.status == ScanStatus::kFirst) f.information.setZero();
  frames_[scan.stamp_ns] = f;
  if (localizer_ && !first_keyframe_) CarryStart(scan.stamp_ns);
  if (localizer_ && !track_.start()) {
    propose = FindStart(scan.stamp_ns, std::move(r.points), ctx);
  } else if (options_.loop_closure.enabled || options_.map_scans || localizer_) {
    // The odometry's copy of the points, moved here and placed in the body frame.
    for (auto& p : r.points) p = T_body_lidar_ * p;
    scan_points_[scan.stamp_ns] = std::move(r.points);
    // A scan's keyframe is decided within a few scans; before the first keyframe (the IMU
    // still initializing) none is, so only the latest scans are kept.
    constexpr std::size_t kRecentScans = 32;
    while (scan_points_.size() > kRecentScans) scan_points_.erase(scan_points_.begin());
  }
  // Pruned to the window in OnOptimized.
  if (options_.map_from_optimized && r.is_keyframe) map_keyframes_[r.keyframe_id] = scan.stamp_ns;
  ctx.ReportFramePose(scan.stamp_ns, f.T_odom_body);
  if (ctx.WantsKeyframeData()) AttachScan(scan_ptr, r, ctx);
  if (propose) ctx.ProposeKeyframe(scan.stamp_ns);
  EmitReady(ctx);
}

void LidarFrontend::LogScan(const OdometryResult& r, EstimatorContext& ctx) const {
  std::ostringstream s;
  s << "lidar: scan at t=" << core::FormatSeconds(r.stamp_ns) << " s " << ToString(r.status) << ": "
    << r.num_source << " of " << r.num_input << " points registered, " << r.registration.iterations
    << " iterations, inlier ratio " << r.fit.inlier_ratio << ", rms " << r.fit.rms_residual_m
    << " m, sigma " << r.sigma_m << " m";
  ctx.log().Debug(s.str());
}

void LidarFrontend::AttachScan(const std::shared_ptr<const core::LidarScan>& scan,
                               const OdometryResult& r, EstimatorContext& ctx) const {
  core::KeyframeData data;
  data.stamp_ns = scan->stamp_ns;
  data.source = name();
  data.scan = scan;  // shared, not copied: the consumer deskews it with the knots
  data.T_body_lidar = T_body_lidar_;
  data.sweep_knots = r.sweep_knots;
  data.sweep_start_s = r.sweep_start_s;
  data.sweep_duration_s = r.sweep_duration_s;
  ctx.AttachKeyframeData(std::move(data));
}

void LidarFrontend::OnOptimized(const std::vector<core::NavState>& window, EstimatorContext& ctx) {
  (void)ctx;
  if (!options_.map_from_optimized || window.empty()) return;
  // Frames and map keyframes older than the window are left where they are.
  const core::Timestamp oldest = window.front().stamp_ns;
  frames_.erase(frames_.begin(), frames_.lower_bound(oldest));
  for (auto it = map_keyframes_.begin(); it != map_keyframes_.end();)
    it = it->second < oldest ? map_keyframes_.erase(it) : std::next(it);
  // Anchor: the oldest window keyframe the LiDAR registered. The optimized poses are taken
  // relative to it, so the map older than the window stays where it is.
  const core::NavState* anchor = nullptr;
  for (const auto& s : window)
    if (frames_.count(s.stamp_ns) > 0) {
      anchor = &s;
      break;
    }
  if (anchor == nullptr) return;
  const core::SE3 T_odom_world =
      frames_.at(anchor->stamp_ns).T_odom_body * anchor->T_world_body.Inverse();
  // Left corrections C (odom frame, body poses): revised = C * registered.
  std::map<core::Timestamp, core::SE3> corrections;
  double largest_m = 0.0, largest_rad = 0.0;
  for (const auto& s : window) {
    const auto it = frames_.find(s.stamp_ns);
    if (it == frames_.end()) continue;
    const core::SE3 revised = T_odom_world * s.T_world_body;
    if (!revised.translation.allFinite() || !revised.rotation.coeffs().allFinite()) return;
    const core::SE3 c = revised * it->second.T_odom_body.Inverse();
    largest_m = std::max(largest_m, c.translation.norm());
    largest_rad = std::max(largest_rad, core::AngleOf(c.rotation));
    corrections[s.stamp_ns] = c;
  }
  if (largest_m < 1e-3 && largest_rad < 1e-4) return;
  // The correction for a stamp: that of the latest corrected keyframe at or before it (the
  // earliest for stamps before them all).
  auto correction_at = [&](core::Timestamp t) -> const core::SE3& {
    auto it = corrections.upper_bound(t);
    return it == corrections.begin() ? it->second : std::prev(it)->second;
  };
  // T_odom_body = T_bl T_map_scan T_bl^-1, so a LiDAR pose moves by T_bl^-1 C T_bl.
  const auto revise_lidar = [&](core::Timestamp t, const core::SE3& T_map_scan) {
    return T_body_lidar_.Inverse() * correction_at(t) * T_body_lidar_ * T_map_scan;
  };
  std::map<std::int64_t, core::SE3> revised_keyframes;
  for (const auto& [id, stamp] : map_keyframes_)
    if (const core::SE3* P = odometry_.local_map().KeyframePose(id))
      revised_keyframes[id] = revise_lidar(stamp, *P);
  const core::SE3& pose = odometry_.pose();
  odometry_.UpdateKeyframePoses(revised_keyframes,
                                last_stamp_ ? revise_lidar(*last_stamp_, pose) : pose);
  for (auto& [t, frame] : frames_) frame.T_odom_body = correction_at(t) * frame.T_odom_body;
  counts_.Add("map_revisions");
}

void LidarFrontend::OnKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                               EstimatorContext& ctx) {
  // A background closure ages by the estimator's keyframes (also those at no scan: a LiDAR gap
  // must not hold it back while its keyframes leave the window).
  if (loop_pending_) ++loop_pending_age_;
  if (previous) {
    pending_keyframes_.emplace_back(*previous, stamp);
    EmitReady(ctx);
  } else if (frames_.count(stamp) > 0) {
    OnKeyframeScan(std::nullopt, stamp, ctx);
  }
  first_keyframe_ = true;
  if (loop_pending_ && loop_pending_age_ >= options_.loop_closure.deliver_after_keyframes)
    DeliverPending(ctx);
}

void LidarFrontend::EmitReady(EstimatorContext& ctx) {
  // A pair is decided once no scan at or before its later keyframe is still held (scans are
  // registered in stamp order).
  std::size_t done = 0;
  while (done < pending_keyframes_.size() &&
         !(held_ && held_->scan->stamp_ns <= pending_keyframes_[done].second)) {
    Emit(pending_keyframes_[done].first, pending_keyframes_[done].second, ctx);
    ++done;
  }
  pending_keyframes_.erase(pending_keyframes_.begin(),
                           pending_keyframes_.begin() + static_cast<std::ptrdiff_t>(done));
}

void LidarFrontend::Emit(core::Timestamp previous, core::Timestamp stamp, EstimatorContext& ctx) {
  const auto a = frames_.find(previous);
  const auto b = frames_.find(stamp);
  // Also after a keyframe that is not at a scan (IMU forced): the scan's place is kept.
  if (b != frames_.end()) OnKeyframeScan(previous, stamp, ctx);
  if (a == frames_.end() || b == frames_.end()) return;  // keyframe not at a scan (IMU forced)
  core::RelativePoseConstraint c;
  c.from_ns = previous;
  c.to_ns = stamp;
  c.T_from_to = a->second.T_odom_body.Inverse() * b->second.T_odom_body;
  c.source = "lidar";
  // rho of b's registration is in b's frame; the factor's translation residual is in a's, its
  // rotation residual Log(q_meas^-1 q_a^-1 q_b) is on the right of b: B = diag(R_ab, I).
  core::Matrix6d B = core::Matrix6d::Identity();
  B.topLeftCorner<3, 3>() = c.T_from_to.rotation.toRotationMatrix();
  c.information = B * b->second.information * B.transpose();
  if (c.information.isZero(0.0)) return;
  ctx.Add(c);
  // With map_from_optimized the window's frames stay for OnOptimized, which prunes them.
  if (!options_.map_from_optimized) frames_.erase(frames_.begin(), a);
}

}  // namespace fieldslam::frontends::lidar
