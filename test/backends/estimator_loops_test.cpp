// The estimator's handling of loop closures end to end, with the odometry frontend and a
// scripted frontend that hands out closures:
//   - backend.loop_loss reaches every place a closure enters the graph: the window (both
//     keyframes in it), the prior anchored on a marginalized keyframe, and the final batch;
//   - relative poses a frontend adds after the final batch (Frontend::AfterBatch) are solved in
//     another batch, and only while it adds some.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "backends/estimator.hpp"
#include "frontends/odometry/odometry_frontend.hpp"
#include "test/backends/circle_run.hpp"

namespace fieldslam {
namespace {

constexpr int kKeyframes = 60;  // a circle of 10 m radius, one keyframe a second

core::Timestamp StampOf(int k) { return test::CircleStamp(k); }
int IndexOf(core::Timestamp stamp) { return test::CircleIndex(stamp); }
core::SE3 Truth(int k) { return test::CircleTruth(k, kKeyframes, 10.0); }
std::vector<core::SE3> Odometry(double yaw_error_rad) {
  return test::DriftingOdometry(kKeyframes, Truth, yaw_error_rad);
}

struct Closure {
  int from = 0;
  int to = 0;
  Eigen::Vector3d error = Eigen::Vector3d::Zero();  // added to the true translation, m
  bool after_batch = false;  // handed out by AfterBatch (first call) instead of OnKeyframe(to)
};

// Hands out scripted loop closures (5 cm, 0.3 deg 1-sigma) between keyframes.
class ScriptedLoops final : public frontends::Frontend {
 public:
  explicit ScriptedLoops(std::vector<Closure> closures, int* after_batch_calls)
      : closures_(std::move(closures)), after_batch_calls_(after_batch_calls) {}
  std::string name() const override { return "loops"; }
  void Consume(const core::Measurement&, frontends::EstimatorContext&) override {}
  void OnKeyframe(std::optional<core::Timestamp>, core::Timestamp stamp,
                  frontends::EstimatorContext& ctx) override {
    for (const Closure& c : closures_)
      if (!c.after_batch && c.to == IndexOf(stamp)) ctx.Add(Make(c));
  }
  void AfterBatch(frontends::EstimatorContext& ctx) override {
    if ((*after_batch_calls_)++ > 0) return;
    for (const Closure& c : closures_)
      if (c.after_batch) ctx.Add(Make(c));
  }

 private:
  static core::RelativePoseConstraint Make(const Closure& c) {
    core::RelativePoseConstraint r;
    r.from_ns = StampOf(c.from);
    r.to_ns = StampOf(c.to);
    r.T_from_to = Truth(c.from).Inverse() * Truth(c.to);
    r.T_from_to.translation += c.error;
    r.information.diagonal() << 400, 400, 400, 40000, 40000, 40000;
    r.source = "loops";
    r.loop_closure = true;
    return r;
  }
  std::vector<Closure> closures_;
  int* after_batch_calls_;
};

struct LoopRun {
  double worst_m = 0.0;       // worst keyframe position error against the truth
  double anchored = 0.0;      // backend counter anchored_relative_poses
  double batch_passes = 0.0;  // backend counter: batches solved
  int after_batch_calls = 0;
};

LoopRun RunLoop(const std::vector<Closure>& closures, const std::string& loss, bool final_batch,
                double yaw_error_rad) {
  backends::EstimatorOptions eo;
  eo.frontends = {"odometry", "loops"};
  eo.keyframe_min_translation_m = 0.1;
  backends::WindowOptions wo;
  wo.window_size = 10;
  wo.final_batch = final_batch;
  wo.loop_loss = loss;
  LoopRun run;
  std::vector<std::unique_ptr<frontends::Frontend>> fronts;
  fronts.push_back(std::make_unique<frontends::odometry::OdometryFrontend>(
      frontends::odometry::OdometryOptions{}));
  fronts.push_back(std::make_unique<ScriptedLoops>(closures, &run.after_batch_calls));
  backends::Estimator estimator(eo, wo, std::move(fronts));
  test::FeedOdometry(estimator, Odometry(yaw_error_rad));
  estimator.Finish();
  const auto keyframes = estimator.Keyframes();
  EXPECT_EQ(keyframes.size(), static_cast<std::size_t>(kKeyframes));
  for (const auto& kf : keyframes)
    run.worst_m = std::max(
        run.worst_m,
        (kf.state.T_world_body.translation - Truth(IndexOf(kf.state.stamp_ns)).translation).norm());
  const auto diagnostics = estimator.Diagnostics();
  if (auto it = diagnostics.find("backend"); it != diagnostics.end()) {
    run.anchored = it->second.ValueOr("anchored_relative_poses", 0.0);
    run.batch_passes = it->second.ValueOr("batch_passes", 0.0);
  }
  return run;
}

// One closure 3 m wrong (a repeating scene's wrong place) over exact odometry: under the
// Cauchy loss the estimate stays on the truth, without a loss the closure bends it.
void ExpectTheLossHoldsTheWrongClosure(const Closure& wrong, bool final_batch, bool anchored) {
  const LoopRun none = RunLoop({wrong}, "none", final_batch, 0.0);
  const LoopRun cauchy = RunLoop({wrong}, "cauchy", final_batch, 0.0);
  std::printf(
      "closure %d -> %d, final batch %d: worst error %.3f m without a loss, %.3f m "
      "under Cauchy (anchored priors %.0f)\n",
      wrong.from, wrong.to, final_batch, none.worst_m, cauchy.worst_m, cauchy.anchored);
  EXPECT_GT(none.worst_m, 0.2);
  EXPECT_LT(cauchy.worst_m, 0.05);
  EXPECT_EQ(cauchy.anchored > 0.0, anchored);
  // With the final batch its result is the one scored (one batch: the frontends add nothing).
  EXPECT_EQ(none.batch_passes, final_batch ? 1.0 : 0.0);
  EXPECT_EQ(cauchy.batch_passes, final_batch ? 1.0 : 0.0);
}

TEST(EstimatorLoops, TheLoopLossHoldsAWrongClosureInTheWindow) {
  // Both keyframes in the window when it arrives (window of 10).
  ExpectTheLossHoldsTheWrongClosure({20, 26, Eigen::Vector3d(3.0, 0.0, 0.0)}, false, false);
}

TEST(EstimatorLoops, TheLoopLossHoldsAWrongClosureToAMarginalizedKeyframe) {
  // Keyframe 5 left the window long before 40: the closure is a prior anchored on its estimate.
  ExpectTheLossHoldsTheWrongClosure({5, 40, Eigen::Vector3d(3.0, 0.0, 0.0)}, false, true);
}

TEST(EstimatorLoops, TheLoopLossHoldsAWrongClosureInTheFinalBatch) {
  ExpectTheLossHoldsTheWrongClosure({5, 40, Eigen::Vector3d(3.0, 0.0, 0.0)}, true, true);
}

TEST(EstimatorLoops, ClosuresFoundAfterTheBatchAreSolvedInASecondBatch) {
  // Odometry turning 0.3 deg a step too much leaves the loop open by metres. Closures handed
  // out after the first batch close it in a second one; AfterBatch is called again after that
  // and adds nothing, so no third batch is solved. Without a loop loss: the closures are right
  // but metres from the drifted estimate, tens of sigma, which the Cauchy loss at 3 sigma
  // down-weights as it would a wrong one (2.98 -> 2.91 m; the loss assumes a start near the
  // truth, as the LiDAR frontend's closures have: lidar_frontend.loop_closure.max_correction_m).
  const double drift = 0.3 * M_PI / 180.0;
  const std::vector<Closure> after = {{0, kKeyframes - 1, Eigen::Vector3d::Zero(), true},
                                      {1, kKeyframes - 2, Eigen::Vector3d::Zero(), true},
                                      {0, kKeyframes - 3, Eigen::Vector3d::Zero(), true}};
  const LoopRun open = RunLoop({}, "none", true, drift);
  const LoopRun closed = RunLoop(after, "none", true, drift);
  std::printf(
      "loop with odometry drift: worst error %.3f m after one batch, %.3f m with the "
      "closures found after it (batches %.0f, AfterBatch calls %d)\n",
      open.worst_m, closed.worst_m, closed.batch_passes, closed.after_batch_calls);
  EXPECT_GT(open.worst_m, 2.0);
  EXPECT_EQ(open.batch_passes, 1.0);
  EXPECT_EQ(open.after_batch_calls, 1);
  EXPECT_LT(closed.worst_m, 0.5 * open.worst_m);
  EXPECT_EQ(closed.batch_passes, 2.0);
  EXPECT_EQ(closed.after_batch_calls, 2);
}

TEST(EstimatorLoops, WithoutTheFinalBatchAfterBatchIsNotCalled) {
  const LoopRun run = RunLoop({{0, kKeyframes - 1, Eigen::Vector3d::Zero(), true}}, "cauchy", false,
                              0.3 * M_PI / 180.0);
  EXPECT_EQ(run.after_batch_calls, 0);
  EXPECT_EQ(run.batch_passes, 0.0);
}

}  // namespace
}  // namespace fieldslam
