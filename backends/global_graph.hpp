#pragma once
/// The global graph: every keyframe with every archived factor (relative poses, loop closures,
/// IMU intervals, priors), the GNSS positions through the alignment and clock offset, and the
/// landmarks of tight visual coupling, solved at once with Ceres on SuiteSparse (sparse normal
/// Cholesky).
///
/// Online it runs on a worker thread of its own: the estimator prepares a job on its thread
/// (GlobalSolveJob: a copy of the graph's blocks and the factor list, so the worker shares
/// nothing mutable with the window), submits it, and takes the result at a later keyframe
/// without waiting (TakeResult). The result revises the past: the estimator publishes the
/// keyframes that moved as new revisions on the PoseBus, and places the window's keyframes with
/// the correction found where the window meets the solved past (estimator.hpp). It never writes
/// the window's states, so the window and the final solve do not depend on when a worker
/// finished: runs repeat. After the stream, the same solve runs once more on the caller's thread
/// (the final batch) and its result becomes the graph's state.
///
/// Thread-safety: Submit, TakeResult, busy and the destructor from one thread (the estimator's);
/// Solve is a pure function of its job.

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "backends/backend_options.hpp"
#include "backends/graph_state.hpp"
#include "backends/sliding_window_types.hpp"

namespace fieldslam::backends {

/// One global solve, self-contained.
struct GlobalSolveJob {
  GraphState state;                     ///< A copy of the graph's blocks (CopyForSolve).
  std::vector<std::int64_t> keyframes;  ///< Every keyframe, oldest first.
  /// Landmarks to activate with their factors (tight visual coupling), in factor order.
  std::vector<std::int64_t> landmarks;
  std::vector<WindowFactor> factors;  ///< GNSS positions, the archive, the landmarks' factors.
  bool with_alignment = false;        ///< The alignment and clock-offset blocks are solved.
  frontends::GeoAlignment alignment;  ///< Which of them are free.
  int max_iterations = 50;            ///< LM iterations (no time limit: runs repeat).
  /// The newest keyframe it solves (the pose graph: where the solved past meets the window).
  std::int64_t trigger_keyframe = -1;
};

/// What a global solve gives back.
struct GlobalSolveResult {
  GraphState state;  ///< The solved blocks (keyframe states unpacked).
  SolveReport report;
  std::int64_t trigger_keyframe = -1;  ///< GlobalSolveJob::trigger_keyframe.
  std::size_t keyframes = 0;           ///< Keyframes solved.
  double wall_ms = 0.0;                ///< Wall time of the solve, ms.
};

/// The worker and the solve.
class GlobalGraph {
 public:
  GlobalGraph() = default;
  ~GlobalGraph();
  GlobalGraph(const GlobalGraph&) = delete;
  GlobalGraph& operator=(const GlobalGraph&) = delete;

  /// Solves a job on the caller's thread.
  static GlobalSolveResult Solve(GlobalSolveJob job, const WindowOptions& options);
  /// Hands a job to the worker (started on first use); false (the job dropped) when the worker
  /// is still busy with the previous one or holds a result not taken yet.
  bool Submit(GlobalSolveJob job, const WindowOptions& options);
  /// The finished result, if any; never waits.
  std::optional<GlobalSolveResult> TakeResult();
  /// True while a job is queued or solving.
  bool busy() const;
  /// Waits for the worker to finish its job (tests and benchmarks; the estimator never waits).
  void WaitIdle();

 private:
  void Run();

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;
  std::optional<GlobalSolveJob> job_;
  std::optional<GlobalSolveResult> result_;
  WindowOptions options_;
  bool solving_ = false;
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace fieldslam::backends
