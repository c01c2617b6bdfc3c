// The place-recognition guard (frontends/loop/loop_guard.hpp): consistent revisits go to the
// graph once two agree; look-alike places never do.
#include "frontends/loop/loop_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "test/support/recording_context.hpp"

namespace fieldslam {
namespace {

constexpr int kLap = 60;

core::Timestamp StampOf(int k) { return 1'000'000'000LL * (k + 100); }

core::SE3 Circle(int k) {
  const double a = 2.0 * M_PI * k / kLap;
  return core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ())),
                   Eigen::Vector3d(15.0 * std::cos(a), 15.0 * std::sin(a), 0.0));
}

core::RelativePoseConstraint Loop(int from, int to, int true_from) {
  core::RelativePoseConstraint c;
  c.from_ns = StampOf(from);
  c.to_ns = StampOf(to);
  c.T_from_to = Circle(true_from).Inverse() * Circle(to);
  c.information.diagonal() << 400, 400, 400, 40000, 40000, 40000;
  c.loop_closure = true;
  return c;
}

test::RecordingContext Estimates() {
  test::RecordingContext ctx;
  // The estimate: the truth with a slow drift in heading (0.2 deg a keyframe) about the start.
  ctx.predict = [](core::Timestamp t) -> std::optional<core::NavState> {
    const int k = static_cast<int>(t / 1'000'000'000LL) - 100;
    core::NavState s;
    s.stamp_ns = t;
    const core::SE3 drift(
        Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * M_PI / 180.0 * k, Eigen::Vector3d::UnitZ())),
        Eigen::Vector3d::Zero());
    s.T_world_body = drift * Circle(k);
    return s;
  };
  return ctx;
}

// The guard with the path of keyframes 0 .. 2 laps noted, told of the estimate's heading drift
// (0.2 deg a keyframe, 0.13 deg/m: far above the defaults' odometry).
frontends::loop::LoopGuard NotedGuard(const test::RecordingContext& ctx) {
  frontends::loop::LoopGuardOptions o;
  o.max_drift_fraction = 0.1;
  o.max_drift_deg_per_m = 0.3;
  frontends::loop::LoopGuard guard(o);
  for (int k = 0; k < 2 * kLap; ++k)
    guard.NoteKeyframe(StampOf(k), ctx.PredictState(StampOf(k))->T_world_body.translation);
  return guard;
}

TEST(LoopGuard, ALoneRevisitWaitsAndTheSecondHandsBoth) {
  test::RecordingContext ctx = Estimates();
  frontends::loop::LoopGuard guard = NotedGuard(ctx);
  EXPECT_TRUE(guard.Offer(Loop(0, kLap, 0), ctx).empty());
  const auto out = guard.Offer(Loop(1, kLap + 1, 1), ctx);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].to_ns, StampOf(kLap));
  EXPECT_EQ(out[1].to_ns, StampOf(kLap + 1));
  EXPECT_EQ(guard.Offer(Loop(2, kLap + 2, 2), ctx).size(), 1u);
  EXPECT_EQ(guard.handed(), 3u);
}

TEST(LoopGuard, LookAlikePlacesNeverReachTheGraph) {
  test::RecordingContext ctx = Estimates();
  frontends::loop::LoopGuard guard = NotedGuard(ctx);
  std::size_t wrong_handed = 0, true_handed = 0;
  // 20 look-alikes (measured from a place 6, 8, ... 56 keyframes off) among 6 revisits.
  for (int k = 0; k < 26; ++k) {
    const bool revisit = k % 4 == 3 && k / 4 < 6;
    const int to = kLap + k;
    const auto c = revisit ? Loop(k, to, k) : Loop(k, to, k - (6 + 2 * k));
    for (const auto& handed : guard.Offer(c, ctx)) {
      const int from = static_cast<int>(handed.from_ns / 1'000'000'000LL) - 100;
      const int hto = static_cast<int>(handed.to_ns / 1'000'000'000LL) - 100;
      const bool is_revisit = (hto - kLap) == from && from % 4 == 3;
      (is_revisit ? true_handed : wrong_handed) += 1;
    }
  }
  EXPECT_EQ(guard.offered(), 26u);
  EXPECT_EQ(wrong_handed, 0u);
  EXPECT_EQ(true_handed, 6u);
  EXPECT_EQ(guard.withdrawn_later(), 0u);
}

TEST(LoopGuard, HandedLoopsThatALargerConsistentSetLeavesOutAreTakenBack) {
  test::RecordingContext ctx = Estimates();
  frontends::loop::LoopGuard guard = NotedGuard(ctx);
  // Two wrong loops that agree with each other (both measured from two keyframes earlier,
  // about 3 m off) are handed; three true ones then form the larger consistent set.
  EXPECT_TRUE(guard.Offer(Loop(0, kLap, -2), ctx).empty());
  EXPECT_EQ(guard.Offer(Loop(1, kLap + 1, -1), ctx).size(), 2u);
  EXPECT_TRUE(guard.TakeWithdrawn().empty());
  for (int k = 2; k < 5; ++k) guard.Offer(Loop(k, kLap + k, k), ctx);
  const auto withdrawn = guard.TakeWithdrawn();
  ASSERT_EQ(withdrawn.size(), 2u);
  EXPECT_EQ(withdrawn[0].from_ns, StampOf(0));
  EXPECT_EQ(withdrawn[0].to_ns, StampOf(kLap));
  EXPECT_EQ(withdrawn[1].to_ns, StampOf(kLap + 1));
  EXPECT_TRUE(guard.TakeWithdrawn().empty());  // each once
  EXPECT_EQ(guard.handed(), 3u);
  EXPECT_EQ(guard.withdrawn_later(), 2u);
}

TEST(LoopGuard, ALoopFartherOffThanThePathsDriftIsRejectedOutright) {
  test::RecordingContext ctx = Estimates();
  frontends::loop::LoopGuard guard = NotedGuard(ctx);
  // Revisits 1 and 2 claim the place 20 keyframes (31 m, 120 deg) away: beyond 10 % of the
  // lap's 94 m.
  EXPECT_TRUE(guard.Offer(Loop(1, kLap + 1, 21), ctx).empty());
  EXPECT_TRUE(guard.Offer(Loop(2, kLap + 2, 22), ctx).empty());
  EXPECT_EQ(guard.implausible(), 2u);
  EXPECT_EQ(guard.offered(), 2u);
  // Without the path noted, only min_drift_m (1 m) is allowed: the drifted revisits are too.
  frontends::loop::LoopGuard blind;
  EXPECT_TRUE(blind.Offer(Loop(0, kLap, 0), ctx).empty());
  EXPECT_EQ(blind.implausible(), 1u);
}

TEST(LoopGuard, UnknownEstimatesHoldEverything) {
  test::RecordingContext ctx;  // no prediction
  frontends::loop::LoopGuard guard;
  EXPECT_TRUE(guard.Offer(Loop(0, kLap, 0), ctx).empty());
  EXPECT_TRUE(guard.Offer(Loop(1, kLap + 1, 1), ctx).empty());
}

}  // namespace
}  // namespace fieldslam
