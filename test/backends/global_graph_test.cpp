// The online global graph (backends/global_graph.hpp) end to end in the estimator: a loop
// closed to keyframes that left the window long ago revises them on the PoseBus before the
// stream ends, and the final result does not depend on whether (or when) the worker ran.
#include "backends/global_graph.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "backends/estimator.hpp"
#include "backends/factor_builder.hpp"
#include "frontends/loop/loop_guard.hpp"
#include "frontends/odometry/odometry_frontend.hpp"
#include "test/backends/circle_run.hpp"

namespace fieldslam {
namespace {

constexpr int kKeyframes = 80;  // a circle of 20 m radius, one keyframe a second

core::Timestamp StampOf(int k) { return test::CircleStamp(k); }
int IndexOf(core::Timestamp stamp) { return test::CircleIndex(stamp); }
// The last keyframes revisit the start.
core::SE3 Truth(int k) { return test::CircleTruth(k, kKeyframes - 4, 20.0); }
std::vector<core::SE3> Odometry(double yaw_error_rad) {
  return test::DriftingOdometry(kKeyframes, Truth, yaw_error_rad);
}

// Closes the loop online: at each of the last keyframes, a closure to the start's keyframes.
class Revisits final : public frontends::Frontend {
 public:
  std::string name() const override { return "loops"; }
  void Consume(const core::Measurement&, frontends::EstimatorContext&) override {}
  void OnKeyframe(std::optional<core::Timestamp>, core::Timestamp stamp,
                  frontends::EstimatorContext& ctx) override {
    const int to = IndexOf(stamp);
    const int from = to - (kKeyframes - 4);
    if (from < 0) return;
    core::RelativePoseConstraint r;
    r.from_ns = StampOf(from);
    r.to_ns = stamp;
    r.T_from_to = Truth(from).Inverse() * Truth(to);
    r.information.diagonal() << 400, 400, 400, 40000, 40000, 40000;
    r.source = "loops";
    r.loop_closure = true;
    ctx.Add(r);
  }
};

struct CircleRun {
  std::map<std::int64_t, core::KeyframePose> online;  // newest revision seen before Finish
  std::vector<backends::KeyframeRecord> final_keyframes;
  core::Counters backend;
};

double WorstError(const std::map<std::int64_t, core::KeyframePose>& poses) {
  double worst = 0.0;
  for (const auto& [id, p] : poses)
    worst = std::max(worst,
                     (p.T_world_body.translation - Truth(IndexOf(p.stamp_ns)).translation).norm());
  return worst;
}

CircleRun RunCircle(bool online) {
  backends::EstimatorOptions eo;
  eo.frontends = {"odometry", "loops"};
  eo.keyframe_min_translation_m = 0.1;
  backends::WindowOptions wo;
  wo.window_size = 10;
  wo.loop_loss = "none";
  wo.global_graph.online = online;
  std::vector<std::unique_ptr<frontends::Frontend>> fronts;
  fronts.push_back(std::make_unique<frontends::odometry::OdometryFrontend>(
      frontends::odometry::OdometryOptions{}));
  fronts.push_back(std::make_unique<Revisits>());
  backends::Estimator estimator(eo, wo, std::move(fronts));
  auto mailbox = estimator.pose_bus().Subscribe();
  CircleRun run;
  test::FeedOdometry(estimator, Odometry(0.3 * M_PI / 180.0));
  estimator.WaitForGlobalGraph();
  for (const core::KeyframePose& p : mailbox->Poll()) run.online[p.id] = p;
  estimator.Finish();
  run.final_keyframes = estimator.Keyframes();
  run.backend = estimator.Diagnostics().at("backend");
  return run;
}

TEST(GlobalGraph, ALoopRevisesThePastOnThePoseBusBeforeTheStreamEnds) {
  const CircleRun without = RunCircle(false);
  const CircleRun with = RunCircle(true);
  const double before = WorstError(without.online);
  const double after = WorstError(with.online);
  std::printf(
      "circle with odometry drift, closed online: worst published error %.3f m without the "
      "online global graph, %.3f m with it (%.0f solves, %.0f revisions)\n",
      before, after, with.backend.ValueOr("global_solves_applied", 0.0),
      with.backend.ValueOr("global_revisions", 0.0));
  ASSERT_EQ(with.online.size(), static_cast<std::size_t>(kKeyframes));
  EXPECT_GT(before, 2.0);
  EXPECT_LT(after, 0.25 * before);
  EXPECT_GE(with.backend.ValueOr("global_solves_applied", 0.0), 1.0);
  // The start's keyframes left the window long before the loop and were revised after it.
  for (int k = 1; k < 20; ++k) {  // 0 holds the gauge
    const core::KeyframePose& p = with.online.at(k);
    EXPECT_GE(p.revision, 1) << k;
    EXPECT_TRUE(p.final) << k;
  }
}

TEST(GlobalGraph, TheFinalResultDoesNotDependOnTheOnlineSolves) {
  const CircleRun without = RunCircle(false);
  const CircleRun with = RunCircle(true);
  ASSERT_EQ(without.final_keyframes.size(), with.final_keyframes.size());
  for (std::size_t i = 0; i < with.final_keyframes.size(); ++i) {
    const core::SE3& a = without.final_keyframes[i].state.T_world_body;
    const core::SE3& b = with.final_keyframes[i].state.T_world_body;
    EXPECT_EQ(a.translation, b.translation) << i;
    EXPECT_EQ(a.rotation.coeffs(), b.rotation.coeffs()) << i;
  }
}

// A chain of poses with one prior and exact relative poses: the worker's result.
backends::GlobalSolveJob Chain(int n, const core::SE3& step) {
  backends::GlobalSolveJob job;
  core::SE3 truth;
  for (int k = 0; k < n; ++k) {
    core::NavState s;
    s.stamp_ns = StampOf(k);
    s.T_world_body = truth;
    s.T_world_body.translation += Eigen::Vector3d(0.3, -0.2, 0.1) * k;  // a bad start
    job.state.InsertKeyframe(k, s);
    job.keyframes.push_back(k);
    if (k > 0) {
      core::RelativePoseConstraint c;
      c.T_from_to = step;
      c.information = core::Matrix6d::Identity() * 100.0;
      job.factors.push_back(backends::MakeRelativePoseFactor(c, k - 1, k));
    }
    truth = truth * step;
  }
  job.factors.push_back(backends::MakePosePrior(0, core::SE3(), core::Matrix6d::Identity() * 1e4));
  job.trigger_keyframe = n - 1;
  return job;
}

TEST(GlobalGraph, TheWorkerSolvesOneJobAtATimeAndHandsItsResultOnce) {
  const core::SE3 step(Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ())),
                       Eigen::Vector3d(1.0, 0.0, 0.0));
  backends::GlobalGraph graph;
  EXPECT_FALSE(graph.TakeResult());
  EXPECT_FALSE(graph.busy());
  ASSERT_TRUE(graph.Submit(Chain(200, step), backends::WindowOptions{}));
  // A second job while the first is queued, solving or not taken is dropped.
  EXPECT_FALSE(graph.Submit(Chain(10, step), backends::WindowOptions{}));
  graph.WaitIdle();
  EXPECT_FALSE(graph.busy());
  auto result = graph.TakeResult();
  ASSERT_TRUE(result);
  EXPECT_FALSE(graph.TakeResult());
  EXPECT_TRUE(result->report.usable);
  EXPECT_EQ(result->keyframes, 200u);
  EXPECT_EQ(result->trigger_keyframe, 199);
  core::SE3 truth;
  for (int k = 0; k < 200; ++k) {
    EXPECT_LT((result->state.Keyframe(k).state.T_world_body.translation - truth.translation).norm(),
              1e-4)
        << k;
    truth = truth * step;
  }
  // The same job on the caller's thread gives the same result.
  const backends::GlobalSolveResult direct =
      backends::GlobalGraph::Solve(Chain(200, step), backends::WindowOptions{});
  for (int k = 0; k < 200; ++k)
    EXPECT_EQ(direct.state.Keyframe(k).state.T_world_body.translation,
              result->state.Keyframe(k).state.T_world_body.translation);
  // Taken: the worker accepts the next job.
  EXPECT_TRUE(graph.Submit(Chain(10, step), backends::WindowOptions{}));
}

}  // namespace
}  // namespace fieldslam

namespace fieldslam {
namespace {

// Offers the true revisits and 20 wrong closures through the place-recognition guard: a
// keyframe of the first lap paired with a later one, measured as the true motion from a
// look-alike place 6, 9, ... 63 keyframes before it (identical tree rows), each plausible alone.
class GuardedRevisits final : public frontends::Frontend {
 public:
  // The odometry here turns 0.3 deg a keyframe too much (0.18 deg/m): far worse than the
  // guard's defaults allow for, so the guard is told.
  explicit GuardedRevisits(bool wrong) : wrong_(wrong), guard_(Options()) {}
  std::string name() const override { return "loops"; }
  void Consume(const core::Measurement&, frontends::EstimatorContext&) override {}
  void OnKeyframe(std::optional<core::Timestamp>, core::Timestamp stamp,
                  frontends::EstimatorContext& ctx) override {
    const int to = IndexOf(stamp);
    const int lap = kKeyframes - 4;
    if (const auto s = ctx.PredictState(stamp))
      guard_.NoteKeyframe(stamp, s->T_world_body.translation);
    std::vector<core::RelativePoseConstraint> offers;
    if (to >= lap) offers.push_back(Make(to - lap, to, to - lap));
    if (wrong_ && to >= 40 && to < 60) {
      const int k = to - 40;
      offers.push_back(Make(20 + k, to, 20 + k - (6 + 3 * k)));
    }
    for (const auto& c : offers)
      for (const auto& accepted : guard_.Offer(c, ctx)) ctx.Add(accepted);
  }
  const frontends::loop::LoopGuard& guard() const { return guard_; }

 private:
  static frontends::loop::LoopGuardOptions Options() {
    frontends::loop::LoopGuardOptions o;
    o.max_drift_fraction = 0.1;
    o.max_drift_deg_per_m = 0.3;
    return o;
  }
  static core::RelativePoseConstraint Make(int from, int to, int true_from) {
    core::RelativePoseConstraint r;
    r.from_ns = StampOf(from);
    r.to_ns = StampOf(to);
    r.T_from_to = Truth(true_from).Inverse() * Truth(to);
    r.information.diagonal() << 400, 400, 400, 40000, 40000, 40000;
    r.source = "loops";
    r.loop_closure = true;
    return r;
  }
  bool wrong_;
  frontends::loop::LoopGuard guard_;
};

struct GuardedRun {
  double final_worst_m = 0.0;
  std::size_t offered = 0;
  std::size_t handed = 0;
};

GuardedRun RunGuarded(bool wrong) {
  backends::EstimatorOptions eo;
  eo.frontends = {"odometry", "loops"};
  eo.keyframe_min_translation_m = 0.1;
  backends::WindowOptions wo;
  wo.window_size = 10;
  wo.loop_loss = "none";  // the guard alone keeps the wrong ones out
  std::vector<std::unique_ptr<frontends::Frontend>> fronts;
  fronts.push_back(std::make_unique<frontends::odometry::OdometryFrontend>(
      frontends::odometry::OdometryOptions{}));
  auto loops = std::make_unique<GuardedRevisits>(wrong);
  const GuardedRevisits* guard = loops.get();
  fronts.push_back(std::move(loops));
  backends::Estimator estimator(eo, wo, std::move(fronts));
  test::FeedOdometry(estimator, Odometry(0.3 * M_PI / 180.0));
  GuardedRun run;
  run.offered = guard->guard().offered();
  run.handed = guard->guard().handed();
  estimator.Finish();
  for (const auto& kf : estimator.Keyframes())
    run.final_worst_m = std::max(
        run.final_worst_m,
        (kf.state.T_world_body.translation - Truth(IndexOf(kf.state.stamp_ns)).translation).norm());
  return run;
}

TEST(GlobalGraph, WrongLoopsThatPassRegistrationNeverReachTheGraph) {
  const GuardedRun clean = RunGuarded(false);
  const GuardedRun attacked = RunGuarded(true);
  std::printf(
      "guarded revisits: %zu of %zu offered handed to the graph (worst %.3f m); with 20 wrong "
      "ones: %zu of %zu (worst %.3f m)\n",
      clean.handed, clean.offered, clean.final_worst_m, attacked.handed, attacked.offered,
      attacked.final_worst_m);
  EXPECT_EQ(attacked.offered, clean.offered + 20);
  EXPECT_EQ(attacked.handed, clean.handed);
  EXPECT_GE(clean.handed, 3u);
  EXPECT_NEAR(attacked.final_worst_m, clean.final_worst_m, 0.01);
  EXPECT_LT(clean.final_worst_m, 1.0);
}

}  // namespace
}  // namespace fieldslam
