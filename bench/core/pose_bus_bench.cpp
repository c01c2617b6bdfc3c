// The PoseBus's cost per keyframe against the run's length, in the estimator's pattern: each
// new keyframe publishes one solve's batch of the window (new revisions of the 9 older keyframes
// and the new one at revision 0), then the oldest keyframe leaving the window (final). One
// subscriber polls after every keyframe and one reader takes Latest() and holds it until its
// next look. BM_PublishPerKeyframe/N pre-fills the bus with N keyframes in one publication and
// runs kWarmup keyframes (not timed), then times kSteps keyframes; its per_keyframe counter is
// the mean cost of one keyframe: two publications, the poll and the look. BM_WholeRun/N times a
// run from an empty bus to N keyframes, then the finish's publication of every keyframe as final.
// Figures: bench/BENCHMARK.md, "PoseBus publish cost".
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/pose_bus.hpp"

namespace fieldslam {
namespace {

constexpr std::int64_t kWindow = 10;
constexpr int kSteps = 100;
constexpr int kWarmup = 10;

struct Run {
  core::PoseBus bus;
  std::shared_ptr<core::PoseSubscription> subscription = bus.Subscribe();
  std::shared_ptr<const core::PoseSnapshot> held;  // what the reader keeps between looks
  std::int64_t next = 0;                           // id of the next keyframe
  std::size_t polled = 0;
};

core::KeyframePose Pose(std::int64_t id, int revision, bool final) {
  core::KeyframePose p;
  p.id = id;
  p.stamp_ns = id * 100'000'000;
  p.T_world_body.translation = Eigen::Vector3d(0.4 * static_cast<double>(id), 0.0, 2.5);
  p.covariance.diagonal().setConstant(1e-4 * (revision + 1));
  p.revision = revision;
  p.final = final;
  return p;
}

// Keyframes 0..n-1 in one publication: those before the window final, the window's at the
// revision they would have reached.
void Prefill(Run& run, std::int64_t n) {
  std::vector<core::KeyframePose> batch;
  batch.reserve(static_cast<std::size_t>(n));
  for (std::int64_t id = 0; id < n; ++id) {
    const bool in_window = id > n - kWindow;
    batch.push_back(Pose(id, static_cast<int>(in_window ? n - 1 - id : kWindow - 1), !in_window));
  }
  run.bus.Publish(batch);
  run.next = n;
  run.polled += run.subscription->Poll().size();
  run.held = run.bus.Latest();
}

void Step(Run& run) {
  const std::int64_t k = run.next++;
  std::vector<core::KeyframePose> batch;
  batch.reserve(kWindow);
  for (std::int64_t id = std::max<std::int64_t>(0, k - kWindow + 1); id <= k; ++id)
    batch.push_back(Pose(id, static_cast<int>(k - id), false));
  run.bus.Publish(batch);
  if (k >= kWindow - 1) run.bus.Publish({Pose(k - kWindow + 1, kWindow - 1, true)});
  run.polled += run.subscription->Poll().size();
  run.held = run.bus.Latest();
  benchmark::DoNotOptimize(run.held.get());
}

void BM_PublishPerKeyframe(benchmark::State& state) {
  std::unique_ptr<Run> run;
  for (auto _ : state) {
    state.PauseTiming();
    run = std::make_unique<Run>();  // the previous run is freed here, untimed
    Prefill(*run, state.range(0));
    // Untimed too: the first allocations after freeing a whole run sort the allocator's free
    // lists, a cost of the teardown, not of publishing.
    for (int i = 0; i < kWarmup; ++i) Step(*run);
    state.ResumeTiming();
    for (int i = 0; i < kSteps; ++i) Step(*run);
  }
  state.counters["per_keyframe"] = benchmark::Counter(
      kSteps, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PublishPerKeyframe)
    ->Arg(1'000)
    ->Arg(10'000)
    ->Arg(36'000)
    ->Iterations(20)  // fixed: left to the timer, the untimed pre-fill would run thousands of times
    ->Unit(benchmark::kMillisecond);

void BM_WholeRun(benchmark::State& state) {
  const std::int64_t n = state.range(0);
  std::unique_ptr<Run> run;
  for (auto _ : state) {
    state.PauseTiming();
    run = std::make_unique<Run>();  // the previous run is freed here, untimed
    state.ResumeTiming();
    for (std::int64_t i = 0; i < n; ++i) Step(*run);
    std::vector<core::KeyframePose> finish;
    finish.reserve(static_cast<std::size_t>(n));
    for (std::int64_t id = 0; id < n; ++id) finish.push_back(Pose(id, kWindow - 1, true));
    run->bus.Publish(finish);
    run->polled += run->subscription->Poll().size();
    run->held = run->bus.Latest();
    benchmark::DoNotOptimize(run->held.get());
  }
  state.counters["polled"] = static_cast<double>(run->polled);  // updates the subscriber got
  state.counters["per_keyframe"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate |
                                                     benchmark::Counter::kInvert);
}
BENCHMARK(BM_WholeRun)->Arg(36'000)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fieldslam

BENCHMARK_MAIN();
