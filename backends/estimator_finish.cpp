// The estimator's GNSS attachment, publication, final batch and outputs (backends/estimator.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>

#include "backends/estimator.hpp"
#include "backends/estimator_impl.hpp"
#include "backends/factor_builder.hpp"

namespace fieldslam::backends {

namespace {

using KeyframeStamps = std::vector<std::pair<std::int64_t, core::Timestamp>>;

/// The keyframes around `tau`; extrapolates from the last two beyond the newest when
/// `extrapolate`. nullopt when `tau` precedes the first keyframe or cannot be placed.
std::optional<PositionBracket> Bracket(const KeyframeStamps& kfs, core::Timestamp tau,
                                       bool extrapolate, bool allow_at_pose) {
  if (kfs.empty() || tau < kfs.front().second) return std::nullopt;
  auto hi = std::upper_bound(kfs.begin(), kfs.end(), tau,
                             [](core::Timestamp t, const auto& kv) { return t < kv.second; });
  PositionBracket b;
  auto lo = std::prev(hi);
  if (allow_at_pose && std::llabs(tau - lo->second) < 1000) {
    b.a = lo->first;
    b.a_ns = lo->second;
    return b;
  }
  if (hi == kfs.end()) {
    if (!extrapolate || kfs.size() < 2) return std::nullopt;
    hi = lo;
    lo = std::prev(lo);
  }
  b.a = lo->first;
  b.a_ns = lo->second;
  b.b = hi->first;
  b.b_ns = hi->second;
  return b;
}

}  // namespace

void Estimator::AttachPositions(bool final) {
  if (!alignment_) return;
  const frontends::GeoAlignment& a = *alignment_;
  if (impl_->alignment_changed) {
    const bool first = !impl_->alignment_in_window;
    window_.SetSharedBlock(BlockKind::kAlignment, AlignmentValues(a), !a.estimate_alignment);
    window_.SetSharedBlock(BlockKind::kTimeOffset, {a.time_offset_s}, !a.estimate_time_offset);
    if (first && a.estimate_alignment)
      window_.AddFactor(MakeAlignmentPrior(a, a.translation_sigma_m, a.rotation_sigma_rad));
    if (first && a.estimate_time_offset) {
      WindowFactor f = MakeTimeOffsetPrior(a.time_offset_s, options_.time_offset_prior_sigma_s);
      window_.AddFactor(f);
      impl_->archive.push_back(f);
    }
    impl_->alignment_in_window = true;
    impl_->alignment_changed = false;
    impl_->alignment_path_m = 0.0;
    impl_->alignment_path_last.reset();
    impl_->alignment_held = false;
  }
  KeyframeStamps in_window;
  for (const auto& [id, s] : window_.States()) in_window.emplace_back(id, s.stamp_ns);
  std::vector<core::PositionConstraint> still_pending;
  for (const auto& c : impl_->pending_positions) {
    const core::Timestamp tau = c.stamp_ns + core::FromSeconds(a.time_offset_s);
    if (!final && !in_window.empty() && tau > in_window.back().second) {
      still_pending.push_back(c);
      continue;
    }
    impl_->archive_positions.push_back(c);
    const auto bracket = Bracket(in_window, tau, final, !a.estimate_time_offset);
    if (!bracket) {
      counts_.Add("gnss_batch_only");
      continue;
    }
    window_.AddFactor(MakePositionFactor(c, *bracket, a.yaw_only, window_options_));
    counts_.Add("gnss_attached");
  }
  impl_->pending_positions = std::move(still_pending);
}

void Estimator::Publish(bool all_final) {
  std::vector<core::KeyframePose> batch;
  const auto consider = [&](KeyframeRecord& r, bool final) {
    const bool moved = r.revision < 0 ||
                       (r.state.T_world_body.translation - r.published.translation).norm() > 1e-6 ||
                       r.state.T_world_body.rotation.angularDistance(r.published.rotation) > 1e-7;
    if (!moved && !final) return;
    if (moved) r.revision += 1;
    r.published = r.state.T_world_body;
    core::KeyframePose p;
    p.id = r.id;
    p.stamp_ns = r.state.stamp_ns;
    p.T_world_body = r.state.T_world_body;
    p.revision = r.revision;
    p.final = final;
    p.covariance = r.covariance;
    batch.push_back(p);
  };
  if (all_final) {
    for (auto& [id, r] : history_) consider(r, true);
  } else {
    for (const auto& [id, s] : window_.States()) consider(history_[id], false);
  }
  if (!batch.empty()) bus_.Publish(batch);
}

bool Estimator::RunBatch() {
  const auto t0 = std::chrono::steady_clock::now();
  WindowOptions options = window_options_;
  options.linear_solver = "sparse_normal_cholesky";
  // Only the batch's states are taken over (below): its marginal covariances, over every
  // keyframe, would cost more than the solve and be thrown away.
  options.compute_covariance = false;
  const int passes = alignment_ && alignment_->estimate_time_offset ? 3 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    SlidingWindow batch(options);
    KeyframeStamps all;
    for (const auto& [id, r] : history_) {
      batch.AddKeyframe(id, r.state);
      all.emplace_back(id, r.state.stamp_ns);
    }
    if (impl_->alignment_in_window) {
      batch.SetSharedBlock(BlockKind::kAlignment, AlignmentValues(*alignment_),
                           !alignment_->estimate_alignment);
      batch.SetSharedBlock(BlockKind::kTimeOffset, {alignment_->time_offset_s},
                           !alignment_->estimate_time_offset);
      for (const auto& c : impl_->archive_positions) {
        const auto bracket = Bracket(all, c.stamp_ns + core::FromSeconds(alignment_->time_offset_s),
                                     true, !alignment_->estimate_time_offset);
        if (bracket)
          batch.AddFactor(MakePositionFactor(c, *bracket, alignment_->yaw_only, window_options_));
      }
    }
    for (const WindowFactor& f : impl_->archive) batch.AddFactor(f);
    impl_->landmarks.AddToBatch(batch);
    const SolveReport report = batch.Solve(window_options_.batch_max_iterations);
    counts_.Add("batch_iterations", report.iterations);
    if (!report.usable) {
      logger_->Warn("backend: final batch solve not usable (" + report.message +
                    "); keeping the window estimates");
      return false;
    }
    for (const auto& [id, s] : batch.States()) history_[id].state = s;
    if (impl_->alignment_in_window) {
      alignment_->T_geo_world = AlignmentFromValues(batch.SharedBlock(BlockKind::kAlignment));
      alignment_->time_offset_s = batch.SharedBlock(BlockKind::kTimeOffset).at(0);
    }
  }
  Time("backend", "batch",
       std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  return true;
}

void Estimator::Finish() {
  FinishFrontends();
  if (!history_.empty()) {
    AttachPositions(true);
    if (window_options_.final_batch && history_.size() >= 2) {
      // Constraints the frontends find from a usable batch's estimates: another batch with
      // them, while they find more (each frontend limits its own passes, e.g.
      // lidar_frontend.loop_closure.batch_passes; kMaxBatchPasses guards against one that
      // never stops).
      constexpr int kMaxBatchPasses = 101;
      counts_.Set("batch_passes", 1.0);
      bool usable = RunBatch();
      while (usable && counts_.ValueOr("batch_passes", 0.0) < kMaxBatchPasses &&
             AfterBatchFrontends()) {
        counts_.Add("batch_passes");
        usable = RunBatch();
      }
    }
  }
  Publish(true);
  bus_.Close();
}

std::vector<KeyframeRecord> Estimator::Keyframes() const {
  std::vector<KeyframeRecord> out;
  for (const auto& [id, r] : history_) out.push_back(r);
  return out;
}

core::Trajectory Estimator::Trajectory() const {
  core::Trajectory out;
  if (!frames_.empty()) {
    // Every reported frame is written, also those before the first keyframe: they are placed
    // from the first keyframe with the frontend's own odometry, which ran without the
    // estimator's prediction (an IMU still initializing). Diagnostics() counts them
    // ("frames_before_first_keyframe") so an evaluation can tell the start-up apart.
    for (const auto& [stamp, T] : frames_) {
      if (const auto pose = FramePose(stamp)) out.push_back({stamp, *pose});
    }
    return out;
  }
  for (const auto& [id, r] : history_) out.push_back({r.state.stamp_ns, r.state.T_world_body});
  return out;
}

core::ModuleCounters Estimator::Diagnostics() const {
  core::ModuleCounters out;
  out["backend"] = counts_;
  out["backend"].Set("keyframes", static_cast<double>(history_.size()));
  out["backend"].Set("marginalized", window_.num_marginalized());
  if (!history_.empty()) {
    const core::Timestamp first = history_.begin()->second.state.stamp_ns;
    out["backend"].Set(
        "frames_before_first_keyframe",
        static_cast<double>(std::distance(frames_.begin(), frames_.lower_bound(first))));
  }
  if (data_router_.active()) {
    out["backend"].Set("keyframe_data_delivered", static_cast<double>(data_router_.delivered()));
    out["backend"].Set("frame_data_not_keyframes", static_cast<double>(data_router_.dropped()));
  }
  for (const auto& f : frontends_) out[f->name()] = f->Diagnostics();
  return out;
}

}  // namespace fieldslam::backends
