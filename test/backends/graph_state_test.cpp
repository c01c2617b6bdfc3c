// The graph's state (backends/graph_state.hpp): its mutators and what the window, the
// publication and the global solves read from it.
#include "backends/graph_state.hpp"

#include <gtest/gtest.h>

#include "backends/factor_builder.hpp"
#include "backends/sliding_window.hpp"
#include "core/error.hpp"

namespace fieldslam {
namespace {

core::NavState At(core::Timestamp stamp, double x) {
  core::NavState s;
  s.stamp_ns = stamp;
  s.T_world_body.translation = Eigen::Vector3d(x, 0.0, 0.0);
  s.v_world = Eigen::Vector3d(1.0, 2.0, 3.0);
  return s;
}

TEST(GraphState, KeyframesGetIncreasingIdsAndAreFoundByStamp) {
  backends::GraphState g;
  EXPECT_TRUE(g.empty());
  EXPECT_THROW(g.Newest(), core::Error);
  EXPECT_EQ(g.AddKeyframe(At(100, 0.0)), 0);
  EXPECT_EQ(g.AddKeyframe(At(200, 1.0)), 1);
  EXPECT_THROW(g.AddKeyframe(At(150, 2.0)), core::Error);  // not after the newest
  EXPECT_THROW(g.InsertKeyframe(1, At(300, 2.0)), core::Error);
  EXPECT_EQ(g.size(), 2u);
  EXPECT_EQ(*g.IdAt(200), 1);
  EXPECT_FALSE(g.IdAt(150));
  EXPECT_EQ(g.Newest().id, 1);
  EXPECT_THROW(g.Keyframe(7), core::Error);
  EXPECT_EQ(g.next_id(), 2);
}

TEST(GraphState, AStateSetIsTheBlocksASolveOptimizes) {
  backends::GraphState g;
  const std::int64_t id = g.AddKeyframe(At(100, 0.0));
  core::NavState s = At(100, 5.0);
  s.gyro_bias = Eigen::Vector3d(0.1, 0.2, 0.3);
  g.SetState(id, s);
  double* pose = g.Values({backends::BlockKind::kPose, id});
  double* speed_bias = g.Values({backends::BlockKind::kSpeedBias, id});
  ASSERT_NE(pose, nullptr);
  ASSERT_NE(speed_bias, nullptr);
  EXPECT_EQ(pose[0], 5.0);
  EXPECT_EQ(speed_bias[0], 1.0);
  EXPECT_EQ(speed_bias[3], 0.1);
  pose[1] = -2.0;  // as a solve writes it
  speed_bias[8] = 0.5;
  g.PullState(id);
  EXPECT_EQ(g.Keyframe(id).state.T_world_body.translation.y(), -2.0);
  EXPECT_EQ(g.Keyframe(id).state.accel_bias.z(), 0.5);
  EXPECT_EQ(g.Values({backends::BlockKind::kPose, 9}), nullptr);
  EXPECT_EQ(g.SizeOf({backends::BlockKind::kPose, id}), 7);
  EXPECT_TRUE(g.IsPose({backends::BlockKind::kPose, id}));
  EXPECT_FALSE(g.IsConstant({backends::BlockKind::kPose, id}));
}

TEST(GraphState, FramesReachTheirKeyframeWhetherReportedBeforeOrAfter) {
  backends::GraphState g;
  const core::SE3 T(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1.0, 2.0, 3.0));
  g.ReportFrame(100, T);
  const std::int64_t a = g.AddKeyframe(At(100, 0.0));
  const std::int64_t b = g.AddKeyframe(At(200, 1.0));
  EXPECT_EQ(g.Keyframe(a).T_odom_body->translation, T.translation);
  EXPECT_FALSE(g.Keyframe(b).T_odom_body);
  g.ReportFrame(200, T);  // a scan held for its deskew, reported after its keyframe
  EXPECT_EQ(g.Keyframe(b).T_odom_body->translation, T.translation);
  EXPECT_EQ(g.Frames().size(), 2u);
}

TEST(GraphState, APublicationCarriesANewRevisionOnlyWhenTheKeyframeMoved) {
  backends::GraphState g;
  const std::int64_t id = g.AddKeyframe(At(100, 0.0));
  auto first = g.Publication(id, false, true);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->revision, 0);
  EXPECT_FALSE(g.Publication(id, false, true));  // did not move
  auto final = g.Publication(id, true, false);   // final: published anyway, same revision
  ASSERT_TRUE(final);
  EXPECT_EQ(final->revision, 0);
  EXPECT_TRUE(final->final);
  g.SetState(id, At(100, 0.5));
  auto moved = g.Publication(id, false, true);
  ASSERT_TRUE(moved);
  EXPECT_EQ(moved->revision, 1);
  EXPECT_EQ(moved->T_world_body.translation.x(), 0.5);
}

TEST(GraphState, TheGlobalEstimatesPlaceThePastAndTheCorrectionTheWindow) {
  backends::GraphState g;
  const std::int64_t a = g.AddKeyframe(At(100, 0.0));
  const std::int64_t b = g.AddKeyframe(At(200, 1.0));
  g.SetGlobalPose(a, core::SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, 3.0, 0.0)));
  const core::SE3 shift(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, 2.0, 0.0));
  g.SetWindowCorrection(shift);
  EXPECT_EQ(g.PublishedPose(a, false).translation, Eigen::Vector3d(0.0, 3.0, 0.0));
  EXPECT_EQ(g.PublishedPose(b, true).translation, Eigen::Vector3d(1.0, 2.0, 0.0));
  // The state itself (what the window and the final solve start from) did not move.
  EXPECT_EQ(g.Keyframe(b).state.T_world_body.translation, Eigen::Vector3d(1.0, 0.0, 0.0));
  g.ClearGlobalEstimates();
  EXPECT_FALSE(g.window_correction());
  EXPECT_EQ(g.PublishedPose(a, false).translation, Eigen::Vector3d::Zero());
}

TEST(GraphState, ASolvedCopyIsTakenOverOnlyByCommit) {
  backends::GraphState g;
  const std::int64_t id = g.AddKeyframe(At(100, 0.0));
  g.SetSharedBlock(backends::BlockKind::kTimeOffset, {0.25}, true);
  g.SetLandmark(3, Eigen::Vector3d(0.0, 0.0, 0.1));
  g.Archive(backends::MakePosePrior(id, core::SE3(), core::Matrix6d::Identity()));
  backends::GraphState copy = g.CopyForSolve();
  EXPECT_TRUE(copy.archive().empty());
  EXPECT_TRUE(copy.IsConstant({backends::BlockKind::kTimeOffset, 0}));
  copy.SetState(id, At(100, 9.0));
  copy.SetSharedBlock(backends::BlockKind::kTimeOffset, {0.5}, false);
  copy.SetLandmark(3, Eigen::Vector3d(0.0, 0.0, 0.2));
  copy.SetLandmark(4, Eigen::Vector3d(0.0, 0.0, 0.3));  // unknown to the graph: not taken over
  EXPECT_EQ(g.Keyframe(id).state.T_world_body.translation.x(), 0.0);
  g.Commit(copy);
  EXPECT_EQ(g.Keyframe(id).state.T_world_body.translation.x(), 9.0);
  EXPECT_EQ(g.Values({backends::BlockKind::kPose, id})[0], 9.0);
  EXPECT_EQ(g.SharedBlock(backends::BlockKind::kTimeOffset).at(0), 0.5);
  EXPECT_TRUE(g.IsConstant({backends::BlockKind::kTimeOffset, 0}));  // flags stay the graph's
  EXPECT_EQ(g.Landmark(3)->z(), 0.2);
  EXPECT_FALSE(g.Landmark(4));
  EXPECT_EQ(g.archive().size(), 1u);
}

TEST(GraphState, TheAlignmentReadsItsBlocksOnceAttached) {
  backends::GraphState g;
  EXPECT_FALSE(g.GeoAlignment());
  frontends::GeoAlignment a;
  a.yaw_only = true;
  a.T_geo_world.translation = Eigen::Vector3d(10.0, 0.0, 0.0);
  a.time_offset_s = 0.1;
  g.SetGeoAlignment(a);
  EXPECT_TRUE(g.alignment()->changed);
  EXPECT_EQ(g.GeoAlignment()->T_geo_world.translation.x(), 10.0);
  // Attached (the GNSS maker), then moved by a solve: the blocks are the estimate.
  g.SetSharedBlock(backends::BlockKind::kAlignment, {12.0, 0.0, 0.0, 0.0}, false);
  g.SetSharedBlock(backends::BlockKind::kTimeOffset, {0.2}, false);
  g.alignment()->changed = false;
  g.alignment()->in_window = true;
  EXPECT_EQ(g.GeoAlignment()->T_geo_world.translation.x(), 12.0);
  EXPECT_EQ(g.GeoAlignment()->time_offset_s, 0.2);
  EXPECT_TRUE(g.GeoAlignment()->yaw_only);
}

TEST(GraphState, AWindowOverTheGraphSolvesItsBlocksInPlace) {
  backends::GraphState g;
  backends::SlidingWindow window(backends::WindowOptions{}, g);
  const std::int64_t a = g.AddKeyframe(At(100, 0.0));
  window.AddKeyframe(a, g.Keyframe(a).state);
  const std::int64_t b = g.AddKeyframe(At(200, 3.0));
  window.AddKeyframe(b, g.Keyframe(b).state);
  window.AddFactor(backends::MakePosePrior(a, core::SE3(), core::Matrix6d::Identity() * 1e4));
  core::RelativePoseConstraint c;
  c.T_from_to.translation = Eigen::Vector3d(1.0, 0.0, 0.0);
  window.AddFactor(backends::MakeRelativePoseFactor(c, a, b));
  EXPECT_TRUE(window.Solve().usable);
  EXPECT_NEAR(g.Keyframe(b).state.T_world_body.translation.x(), 1.0, 1e-6);
  // A factor on a keyframe the graph holds but the window does not is refused.
  const std::int64_t outside = g.AddKeyframe(At(300, 4.0));
  EXPECT_THROW(window.AddFactor(backends::MakeRelativePoseFactor(c, b, outside)), core::Error);
  window.MarginalizeOldest();
  EXPECT_FALSE(window.Contains(a));
  EXPECT_TRUE(g.HasKeyframe(a));  // it left the window, not the graph
}

}  // namespace
}  // namespace fieldslam
