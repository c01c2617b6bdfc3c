#include "backends/global_graph.hpp"

#include <pthread.h>
#include <sched.h>

#include <chrono>

#include "backends/factor_builder.hpp"
#include "backends/sliding_window.hpp"

namespace fieldslam::backends {

namespace {

// The worker only takes time the sensor-rate path leaves over: on a busy core, a solve at
// normal priority would share the core with the estimator and delay keyframes. Where the
// scheduler refuses, it stays at normal priority.
void SetIdle(std::thread::native_handle_type thread, bool idle) {
  sched_param param{};
  param.sched_priority = 0;
  pthread_setschedparam(thread, idle ? SCHED_IDLE : SCHED_OTHER, &param);
}

}  // namespace

GlobalGraph::~GlobalGraph() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (!worker_.joinable()) return;
  // Someone waits for it now: on saturated cores an idle-class solve would take far longer.
  SetIdle(worker_.native_handle(), false);
  worker_.join();
}

GlobalSolveResult GlobalGraph::Solve(GlobalSolveJob job, const WindowOptions& window_options) {
  const auto t0 = std::chrono::steady_clock::now();
  WindowOptions options = window_options;
  options.linear_solver = "sparse_normal_cholesky";
  // Only the states are taken over: marginal covariances over every keyframe would cost more
  // than the solve.
  options.compute_covariance = false;
  GlobalSolveResult out;
  out.trigger_keyframe = job.trigger_keyframe;
  out.keyframes = job.keyframes.size();
  {
    SlidingWindow solve(options, job.state);
    for (std::int64_t id : job.keyframes) solve.AddKeyframe(id, job.state.Keyframe(id).state);
    if (job.with_alignment) {
      const frontends::GeoAlignment& a = job.alignment;
      solve.SetSharedBlock(BlockKind::kAlignment, job.state.SharedBlock(BlockKind::kAlignment),
                           !a.estimate_alignment);
      solve.SetSharedBlock(BlockKind::kTimeOffset, job.state.SharedBlock(BlockKind::kTimeOffset),
                           !a.estimate_time_offset);
      if (a.estimate_scale)
        solve.SetSharedBlock(BlockKind::kGeoScale, job.state.SharedBlock(BlockKind::kGeoScale),
                             false);
    }
    for (std::int64_t id : job.landmarks)
      solve.AddLandmark(id, job.state.Landmark(id).value_or(Eigen::Vector3d::Zero()));
    for (WindowFactor& f : job.factors) solve.AddFactor(std::move(f));
    out.report = solve.Solve(job.max_iterations);
  }
  out.state = std::move(job.state);
  out.wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

bool GlobalGraph::Submit(GlobalSolveJob job, const WindowOptions& options) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (job_ || solving_ || result_) return false;
    job_ = std::move(job);
    options_ = options;
    if (!worker_.joinable()) worker_ = std::thread([this] { Run(); });
  }
  wake_.notify_all();
  return true;
}

std::optional<GlobalSolveResult> GlobalGraph::TakeResult() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<GlobalSolveResult> out = std::move(result_);
  result_.reset();
  return out;
}

bool GlobalGraph::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return job_.has_value() || solving_;
}

void GlobalGraph::WaitIdle() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (worker_.joinable()) SetIdle(worker_.native_handle(), false);
  idle_.wait(lock, [this] { return !job_ && !solving_; });
  if (worker_.joinable()) SetIdle(worker_.native_handle(), true);
}

void GlobalGraph::Run() {
  SetIdle(pthread_self(), true);
  for (;;) {
    GlobalSolveJob job;
    WindowOptions options;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || job_.has_value(); });
      if (stop_) return;
      job = std::move(*job_);
      job_.reset();
      options = options_;
      solving_ = true;
    }
    GlobalSolveResult result = Solve(std::move(job), options);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      result_ = std::move(result);
      solving_ = false;
    }
    idle_.notify_all();
  }
}

}  // namespace fieldslam::backends
