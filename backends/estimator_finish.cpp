// The estimator's publication, final batch and outputs (backends/estimator.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>

#include "backends/constraint_makers.hpp"
#include "backends/estimator.hpp"
#include "backends/factor_builder.hpp"

namespace fieldslam::backends {

void Estimator::Publish(bool all_final) {
  std::vector<core::KeyframePose> batch;
  const auto consider = [&](std::int64_t id, bool final) {
    if (auto p = graph_.Publication(id, final)) batch.push_back(*p);
  };
  if (all_final) {
    for (const auto& [stamp, id] : graph_.IdsByStamp()) consider(id, true);
  } else {
    for (const auto& [id, s] : window_.States()) consider(id, false);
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
  const std::optional<frontends::GeoAlignment> alignment = graph_.GeoAlignment();
  const bool with_alignment = graph_.alignment() && graph_.alignment()->in_window;
  const int passes = alignment && alignment->estimate_time_offset ? 3 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    // A copy to solve: the graph takes the result only when it is usable.
    GraphState solved = graph_.CopyForSolve();
    SlidingWindow batch(options, solved);
    std::vector<std::pair<std::int64_t, core::Timestamp>> all;
    for (const auto& [stamp, id] : graph_.IdsByStamp()) {
      batch.AddKeyframe(id, graph_.Keyframe(id).state);
      all.emplace_back(id, stamp);
    }
    if (with_alignment) {
      const frontends::GeoAlignment a = *graph_.GeoAlignment();
      batch.SetSharedBlock(BlockKind::kAlignment, AlignmentValues(a), !a.estimate_alignment);
      batch.SetSharedBlock(BlockKind::kTimeOffset, {a.time_offset_s}, !a.estimate_time_offset);
      for (const auto& c : graph_.archive_positions()) {
        const auto bracket = BracketPosition(all, c.stamp_ns + core::FromSeconds(a.time_offset_s),
                                             true, !a.estimate_time_offset);
        if (bracket) batch.AddFactor(MakePositionFactor(c, *bracket, a.yaw_only, window_options_));
      }
    }
    for (const WindowFactor& f : graph_.archive()) batch.AddFactor(f);
    landmarks_.AddToBatch(batch);
    const SolveReport report = batch.Solve(window_options_.batch_max_iterations);
    counts_.Add("batch_iterations", report.iterations);
    if (!report.usable) {
      logger_->Warn("backend: final batch solve not usable (" + report.message +
                    "); keeping the window estimates");
      return false;
    }
    graph_.Commit(solved);
  }
  Time("backend", "batch",
       std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  return true;
}

void Estimator::Finish() {
  FinishFrontends();
  if (!graph_.empty()) {
    AttachConstraints(AttachPhase::kFinal);
    if (window_options_.final_batch && graph_.size() >= 2) {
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
  out.reserve(graph_.size());
  for (const auto& [stamp, id] : graph_.IdsByStamp()) out.push_back(graph_.Keyframe(id));
  return out;
}

core::Trajectory Estimator::Trajectory() const {
  core::Trajectory out;
  const auto& frames = graph_.Frames();
  if (!frames.empty()) {
    // Every reported frame is written, also those before the first keyframe: they are placed
    // from the first keyframe with the frontend's own odometry, which ran without the
    // estimator's prediction (an IMU still initializing). Diagnostics() counts them
    // ("frames_before_first_keyframe") so an evaluation can tell the start-up apart.
    for (const auto& [stamp, T] : frames) {
      if (const auto pose = FramePose(stamp)) out.push_back({stamp, *pose});
    }
    return out;
  }
  for (const auto& [stamp, id] : graph_.IdsByStamp())
    out.push_back({stamp, graph_.Keyframe(id).state.T_world_body});
  return out;
}

core::ModuleCounters Estimator::Diagnostics() const {
  core::ModuleCounters out;
  out["backend"] = counts_;
  out["backend"].Set("keyframes", static_cast<double>(graph_.size()));
  out["backend"].Set("marginalized", window_.num_marginalized());
  if (!graph_.empty()) {
    const core::Timestamp first = graph_.IdsByStamp().begin()->first;
    const auto& frames = graph_.Frames();
    out["backend"].Set(
        "frames_before_first_keyframe",
        static_cast<double>(std::distance(frames.begin(), frames.lower_bound(first))));
  }
  if (data_router_.active()) {
    out["backend"].Set("keyframe_data_delivered", static_cast<double>(data_router_.delivered()));
    out["backend"].Set("frame_data_not_keyframes", static_cast<double>(data_router_.dropped()));
  }
  for (const auto& f : frontends_) out[f->name()] = f->Diagnostics();
  return out;
}

}  // namespace fieldslam::backends
