// LidarFrontend's loop closure: each keyframe's scan stored and registered against the earlier
// keyframes of its place (on the TBB worker or here), the consistency guard, the closures
// searched again after the final batch (frontends/lidar/loop_closure.hpp).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <sstream>

#include "frontends/lidar/lidar_frontend.hpp"

namespace fieldslam::frontends::lidar {

void LidarFrontend::AfterBatch(EstimatorContext& ctx) {
  if (!options_.loop_closure.enabled || batch_passes_ >= options_.loop_closure.batch_passes) return;
  ++batch_passes_;
  if (loop_pending_) DeliverPending(ctx);
  const auto pose_of = [&ctx](core::Timestamp t) {
    const std::optional<core::NavState> s = ctx.PredictState(t);
    return s ? std::optional<core::SE3>(s->T_world_body) : std::nullopt;
  };
  // The candidates in stamp order (the rate limit as online), registered in parallel a chunk
  // at a time (each job holds its submap).
  constexpr std::size_t kChunk = 8;
  loop_.ResetRateLimit();
  std::vector<LoopAttempt> attempts;
  std::vector<LoopJob> jobs;
  const auto solve = [&] {
    const std::size_t first = attempts.size();
    attempts.resize(first + jobs.size());
    odometry_.arena().execute([&] {
      tbb::parallel_for(std::size_t{0}, jobs.size(),
                        [&](std::size_t i) { attempts[first + i] = loop_.TrySolve(jobs[i]); });
    });
    jobs.clear();
  };
  for (const core::Timestamp stamp : loop_.Stamps()) {
    if (loop_closed_.count(stamp) > 0) continue;
    if (std::optional<LoopJob> job = loop_.Prepare(stamp, pose_of)) jobs.push_back(std::move(*job));
    if (jobs.size() == kChunk) solve();
  }
  solve();
  const double closed = counts_.ValueOr("loop_closures", 0.0);
  counts_.Add("loop_batch_attempts", static_cast<double>(attempts.size()));
  for (const LoopAttempt& a : attempts) Deliver(a, ctx);
  counts_.Add("loop_batch_closures", counts_.ValueOr("loop_closures", 0.0) - closed);
}

void LidarFrontend::CloseLoop(core::Timestamp stamp, const std::vector<Eigen::Vector3d>& points,
                              EstimatorContext& ctx) {
  const std::size_t forgotten = loop_.forgotten();
  const std::optional<core::NavState> estimate = ctx.PredictState(stamp);
  loop_.AddKeyframe(stamp, points,
                    estimate ? std::optional<core::SE3>(estimate->T_world_body) : std::nullopt);
  if (estimate) loop_guard_.NoteKeyframe(stamp, estimate->T_world_body.translation);
  if (loop_.forgotten() > forgotten) {
    if (forgotten == 0)
      ctx.log().Warn(
          "lidar: loop closure keeps lidar_frontend.loop_closure.max_stored_points; "
          "from t=" +
          core::FormatSeconds(stamp) +
          " s on the oldest keyframes are forgotten (no closures with them)");
    counts_.Add("loop_keyframes_forgotten", static_cast<double>(loop_.forgotten() - forgotten));
  }
  if (loop_pending_) {
    // Due after a fixed number of estimator keyframes (OnKeyframe), not when the task happens
    // to finish: the same data give the same graph. No second attempt meanwhile.
    if (loop_pending_age_ < options_.loop_closure.deliver_after_keyframes) return;
    DeliverPending(ctx);
  }
  std::optional<LoopJob> job = loop_.Prepare(stamp, [&ctx](core::Timestamp t) {
    const std::optional<core::NavState> s = ctx.PredictState(t);
    return s ? std::optional<core::SE3>(s->T_world_body) : std::nullopt;
  });
  if (!job) return;
  if (!options_.loop_closure.background) {
    Deliver(loop_.Solve(*job), ctx);
    return;
  }
  loop_job_ = std::move(*job);
  loop_pending_ = true;
  loop_pending_age_ = 0;
  // A TBB worker of the odometry's arena runs it while the scans go on (or this thread, at the
  // wait or in the odometry's parallel loops, if none is free). A failure becomes a rejected
  // attempt: an optional closure does not end the run.
  odometry_.arena().execute(
      [this] { loop_task_->run([this] { loop_result_ = loop_.TrySolve(loop_job_); }); });
}

void LidarFrontend::DeliverPending(EstimatorContext& ctx) {
  loop_pending_ = false;
  odometry_.arena().execute([this] { loop_task_->wait(); });
  loop_job_ = LoopJob();  // its points are not needed any more
  Deliver(loop_result_, ctx);
}

void LidarFrontend::Deliver(const LoopAttempt& attempt, EstimatorContext& ctx) {
  if (!attempt.tried) return;
  counts_.Add("loop_attempts");
  const std::string what =
      "lidar: loop closure of the keyframe at t=" + core::FormatSeconds(attempt.constraint.to_ns) +
      " s with the one at t=" + core::FormatSeconds(attempt.constraint.from_ns) + " s";
  if (!attempt.accepted) {
    counts_.Add("loop_rejected");
    // A registration that threw is worth a warning; an ordinary rejection is not.
    if (attempt.failed) {
      ctx.log().Warn(what + " " + attempt.reason);
    } else {
      ctx.log().Debug(what + " rejected: " + attempt.reason);
    }
    return;
  }
  loop_closed_.insert(attempt.constraint.to_ns);
  std::ostringstream s;
  s.precision(3);
  s << what << " (moved the estimate " << attempt.correction_m << " m)";
  if (!attempt.place_recognition) {
    counts_.Add("loop_closures");
    ctx.log().Info(s.str());
    ctx.Add(attempt.constraint);
    return;
  }
  // Found by its descriptor beyond the search radius: to the graph only once consistent.
  counts_.Add("loop_place_candidates");
  const std::vector<core::RelativePoseConstraint> consistent =
      loop_guard_.Offer(attempt.constraint, ctx);
  ctx.log().Debug(s.str() + " by place recognition: " +
                  (consistent.empty() ? "held until a consistent one comes" : "consistent"));
  for (const core::RelativePoseConstraint& c : consistent) {
    counts_.Add("loop_closures");
    counts_.Add("loop_place_closures");
    ctx.log().Info("lidar: loop closure of the keyframe at t=" + core::FormatSeconds(c.to_ns) +
                   " s with the one at t=" + core::FormatSeconds(c.from_ns) +
                   " s by place recognition (consistent with the other closures)");
    ctx.Add(c);
  }
  for (const core::LoopWithdrawal& w : loop_guard_.TakeWithdrawn()) {
    ctx.log().Info("lidar: loop closure of the keyframe at t=" + core::FormatSeconds(w.to_ns) +
                   " s with the one at t=" + core::FormatSeconds(w.from_ns) +
                   " s withdrawn: no longer consistent with the other closures");
    ctx.Add(w);
  }
  counts_.Set("loop_place_withdrawn_later", static_cast<double>(loop_guard_.withdrawn_later()));
  counts_.Set("loop_place_implausible", static_cast<double>(loop_guard_.implausible()));
}

}  // namespace fieldslam::frontends::lidar
