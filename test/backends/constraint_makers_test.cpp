// The factor makers (backends/constraint_makers.hpp): each kind of graph constraint into the
// window and the archive, what waits and what is dropped.
#include "backends/constraint_makers.hpp"

#include <gtest/gtest.h>

#include "core/logger.hpp"

namespace fieldslam {
namespace {

struct Fixture {
  backends::GraphState graph;
  backends::WindowOptions options;
  backends::EstimatorOptions estimator_options;
  backends::SlidingWindow window{options, graph};
  backends::LandmarkBook landmarks;
  core::Counters counts;
  core::MemoryLogger log;
  backends::ConstraintQueue queue;

  std::int64_t Keyframe(core::Timestamp stamp, bool in_window = true) {
    core::NavState s;
    s.stamp_ns = stamp;
    s.T_world_body.translation.x() = static_cast<double>(stamp) * 1e-9;
    const std::int64_t id = graph.AddKeyframe(s);
    if (in_window) window.AddKeyframe(id, s);
    return id;
  }
  backends::MakerContext Context(backends::AttachPhase phase) {
    return backends::MakerContext{graph,   window, landmarks, estimator_options,
                                  options, counts, log,       phase};
  }
  std::size_t Attach(backends::AttachPhase phase) {
    backends::MakerContext ctx = Context(phase);
    queue.AttachAll(ctx);
    return ctx.archived;
  }
};

core::RelativePoseConstraint Relative(core::Timestamp from, core::Timestamp to, bool loop = false) {
  core::RelativePoseConstraint c;
  c.from_ns = from;
  c.to_ns = to;
  c.T_from_to.translation.x() = static_cast<double>(to - from) * 1e-9;
  c.source = "test";
  c.loop_closure = loop;
  return c;
}

TEST(ConstraintMakers, ARelativePoseGoesIntoTheWindowAndTheArchive) {
  Fixture f;
  f.Keyframe(1'000'000'000);
  f.Keyframe(2'000'000'000);
  f.queue.Push(Relative(1'000'000'000, 2'000'000'000));
  EXPECT_EQ(f.Attach(backends::AttachPhase::kKeyframe), 1u);
  EXPECT_EQ(f.window.num_factors(), 1u);
  EXPECT_EQ(f.graph.archive().size(), 1u);
  EXPECT_EQ(f.Attach(backends::AttachPhase::kKeyframe), 0u);  // the queue is empty now
}

TEST(ConstraintMakers, AClosureToAKeyframeThatLeftTheWindowIsAnchoredOnItsEstimate) {
  Fixture f;
  f.Keyframe(1'000'000'000, /*in_window=*/false);
  f.Keyframe(2'000'000'000);
  f.queue.Push(Relative(1'000'000'000, 2'000'000'000, true));
  backends::MakerContext ctx = f.Context(backends::AttachPhase::kKeyframe);
  f.queue.AttachAll(ctx);
  ASSERT_EQ(ctx.loop_ends.size(), 1u);
  EXPECT_EQ(f.counts.ValueOr("anchored_relative_poses", 0.0), 1.0);
  ASSERT_EQ(f.window.num_factors(), 1u);
  ASSERT_EQ(f.graph.archive().size(), 1u);
  EXPECT_TRUE(f.graph.archive()[0].loss);  // backend.loop_loss
}

TEST(ConstraintMakers, BothEndsOutsideTheWindowReachOnlyTheArchive) {
  Fixture f;
  f.Keyframe(1'000'000'000, false);
  f.Keyframe(2'000'000'000, false);
  f.queue.Push(Relative(1'000'000'000, 2'000'000'000));
  f.Attach(backends::AttachPhase::kKeyframe);
  EXPECT_EQ(f.window.num_factors(), 0u);
  EXPECT_EQ(f.graph.archive().size(), 1u);
  EXPECT_EQ(f.counts.ValueOr("relative_poses_batch_only", 0.0), 1.0);
}

TEST(ConstraintMakers, AWithdrawnLoopLeavesTheWindowTheArchiveAndThePoseGraph) {
  Fixture f;
  f.Keyframe(1'000'000'000, false);
  f.Keyframe(2'000'000'000);
  f.Keyframe(3'000'000'000);
  f.queue.Push(Relative(2'000'000'000, 3'000'000'000));
  f.queue.Push(Relative(1'000'000'000, 3'000'000'000, true));
  f.Attach(backends::AttachPhase::kKeyframe);
  ASSERT_EQ(f.window.num_factors(), 2u);
  ASSERT_EQ(f.graph.archive().size(), 2u);
  ASSERT_EQ(f.graph.pose_graph().size(), 1u);
  f.queue.Push(core::LoopWithdrawal{1'000'000'000, 3'000'000'000, "test"});
  backends::MakerContext ctx = f.Context(backends::AttachPhase::kKeyframe);
  f.queue.AttachAll(ctx);
  EXPECT_EQ(f.counts.ValueOr("loops_withdrawn", 0.0), 1.0);
  EXPECT_EQ(ctx.loop_ends.size(), 1u);  // the global graph solves again without it
  EXPECT_EQ(f.window.num_factors(), 1u);
  ASSERT_EQ(f.graph.archive().size(), 1u);
  EXPECT_FALSE(f.graph.archive()[0].loss);  // the odometry stays
  EXPECT_TRUE(f.graph.pose_graph().empty());
  // A withdrawal and a new hand of the same loop before the next keyframe cancel: the loop stays
  // once, as it was.
  f.queue.Push(Relative(2'000'000'000, 3'000'000'000, true));
  f.Attach(backends::AttachPhase::kKeyframe);
  ASSERT_EQ(f.graph.archive().size(), 2u);
  f.queue.Push(core::LoopWithdrawal{2'000'000'000, 3'000'000'000, "test"});
  f.queue.Push(Relative(2'000'000'000, 3'000'000'000, true));
  f.Attach(backends::AttachPhase::kKeyframe);
  EXPECT_EQ(f.graph.archive().size(), 2u);
  EXPECT_EQ(f.counts.ValueOr("loops_withdrawn", 0.0), 1.0);
  // A withdrawal of another source's loop of the same keyframes leaves it alone.
  f.queue.Push(core::LoopWithdrawal{2'000'000'000, 3'000'000'000, "other"});
  f.Attach(backends::AttachPhase::kKeyframe);
  EXPECT_EQ(f.graph.archive().size(), 2u);
  f.queue.Push(core::LoopWithdrawal{2'000'000'000, 3'000'000'000, "test"});
  f.Attach(backends::AttachPhase::kKeyframe);
  EXPECT_EQ(f.graph.archive().size(), 1u);
  EXPECT_EQ(f.counts.ValueOr("loops_withdrawn", 0.0), 2.0);
  // Withdrawn twice, or never handed: counted, nothing else moves.
  f.queue.Push(core::LoopWithdrawal{1'000'000'000, 3'000'000'000, "test"});
  f.queue.Push(core::LoopWithdrawal{2'000'000'000, 3'000'000'000, "test"});
  f.Attach(backends::AttachPhase::kKeyframe);
  EXPECT_EQ(f.counts.ValueOr("loop_withdrawals_unknown", 0.0), 3.0);  // "other" counted above
  EXPECT_EQ(f.graph.archive().size(), 1u);
}

TEST(ConstraintMakers, ARelativePoseNotBetweenKeyframesIsDroppedWithAWarning) {
  Fixture f;
  f.Keyframe(1'000'000'000);
  f.queue.Push(Relative(1'000'000'000, 1'500'000'000));
  core::RelativePoseConstraint nan = Relative(1'000'000'000, 1'000'000'000);
  f.queue.Push(nan);
  f.Attach(backends::AttachPhase::kKeyframe);
  EXPECT_EQ(f.counts.ValueOr("dropped_constraints", 0.0), 2.0);
  EXPECT_EQ(f.graph.archive().size(), 0u);
  EXPECT_FALSE(f.log.records().empty());
}

TEST(ConstraintMakers, AfterTheStreamRelativePosesReachTheArchiveOnly) {
  Fixture f;
  f.Keyframe(1'000'000'000);
  f.Keyframe(2'000'000'000);
  f.queue.Push(Relative(1'000'000'000, 2'000'000'000));
  EXPECT_EQ(f.Attach(backends::AttachPhase::kArchive), 1u);
  EXPECT_EQ(f.window.num_factors(), 0u);
  EXPECT_EQ(f.graph.archive().size(), 1u);
}

TEST(ConstraintMakers, AnImuIntervalNeedsItsTwoKeyframes) {
  Fixture f;
  f.Keyframe(1'000'000'000);
  f.Keyframe(2'000'000'000);
  core::ImuConstraint good;
  good.preintegrated.start_ns = 1'000'000'000;
  good.preintegrated.end_ns = 2'000'000'000;
  good.preintegrated.dt_s = 1.0;
  good.preintegrated.covariance = core::PreintegratedImu::Matrix15d::Identity() * 1e-4;
  core::ImuConstraint empty = good;
  empty.preintegrated.dt_s = 0.0;
  core::ImuConstraint dangling = good;
  dangling.preintegrated.end_ns = 3'000'000'000;
  f.queue.Push(good);
  f.queue.Push(empty);
  f.queue.Push(dangling);
  f.Attach(backends::AttachPhase::kKeyframe);
  EXPECT_EQ(f.graph.archive().size(), 1u);
  EXPECT_EQ(f.counts.ValueOr("dropped_constraints", 0.0), 2.0);
}

TEST(ConstraintMakers, APositionWaitsForTheKeyframeAfterIt) {
  Fixture f;
  frontends::GeoAlignment a;
  a.yaw_only = true;
  f.graph.SetGeoAlignment(a);
  f.Keyframe(1'000'000'000);
  f.Keyframe(2'000'000'000);
  core::PositionConstraint inside;
  inside.stamp_ns = 1'500'000'000;
  core::PositionConstraint beyond;
  beyond.stamp_ns = 2'500'000'000;
  f.queue.Push(inside);
  f.queue.Push(beyond);
  f.Attach(backends::AttachPhase::kKeyframe);
  // The alignment's blocks and prior entered with the first attachment.
  EXPECT_TRUE(f.graph.alignment()->in_window);
  EXPECT_FALSE(f.graph.alignment()->changed);
  EXPECT_EQ(f.graph.SharedBlock(backends::BlockKind::kAlignment).size(), 4u);
  EXPECT_EQ(f.counts.ValueOr("gnss_attached", 0.0), 1.0);
  EXPECT_EQ(f.graph.archive_positions().size(), 1u);
  // The stream ends: the waiting fix is placed by extrapolation.
  f.Attach(backends::AttachPhase::kFinal);
  EXPECT_EQ(f.counts.ValueOr("gnss_attached", 0.0), 2.0);
  EXPECT_EQ(f.graph.archive_positions().size(), 2u);
}

TEST(ConstraintMakers, PositionsWaitForAnAlignment) {
  Fixture f;
  f.Keyframe(1'000'000'000);
  f.Keyframe(2'000'000'000);
  core::PositionConstraint p;
  p.stamp_ns = 1'500'000'000;
  f.queue.Push(p);
  f.Attach(backends::AttachPhase::kKeyframe);
  EXPECT_EQ(f.graph.archive_positions().size(), 0u);
  f.graph.SetGeoAlignment(frontends::GeoAlignment{});
  f.Attach(backends::AttachPhase::kKeyframe);
  EXPECT_EQ(f.graph.archive_positions().size(), 1u);
}

TEST(ConstraintMakers, BracketsPlaceAFixBetweenOrOnKeyframes) {
  const std::vector<std::pair<std::int64_t, core::Timestamp>> kfs = {{0, 100}, {1, 200}, {2, 300}};
  EXPECT_FALSE(backends::BracketPosition(kfs, 50, true, true));
  auto between = backends::BracketPosition(kfs, 250, false, false);
  ASSERT_TRUE(between);
  EXPECT_EQ(between->a, 1);
  EXPECT_EQ(*between->b, 2);
  auto on = backends::BracketPosition(kfs, 200, false, true);
  ASSERT_TRUE(on);
  EXPECT_FALSE(on->b);
  EXPECT_FALSE(backends::BracketPosition(kfs, 350, false, false));
  auto beyond = backends::BracketPosition(kfs, 350, true, false);
  ASSERT_TRUE(beyond);
  EXPECT_EQ(beyond->a, 1);
  EXPECT_EQ(*beyond->b, 2);
}

}  // namespace
}  // namespace fieldslam
