// evo's former rpe-for-each on small constructed trajectories: the pair filters of each mode,
// the two-pass association, and the errors. (The agreement with evo's own stored results is
// in evo_reference_test.cpp.)
#include "eval/rpe_for_each.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/error.hpp"
#include "test/support/files.hpp"

namespace fieldslam::eval {
namespace {

/// Poses along x with the given step lengths, yaw `yaw_deg[k]` at pose k (0 when absent).
std::vector<Pose34> Line(const std::vector<double>& steps,
                         const std::vector<double>& yaw_deg = {}) {
  std::vector<Pose34> poses;
  double x = 0.0;
  for (std::size_t k = 0; k <= steps.size(); ++k) {
    Pose34 p = Pose34::Zero();
    const double yaw = k < yaw_deg.size() ? yaw_deg[k] * M_PI / 180.0 : 0.0;
    p.leftCols<3>() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p(0, 3) = x;
    poses.push_back(p);
    if (k < steps.size()) x += steps[k];
  }
  return poses;
}

io::TrajectoryTable Table(const std::vector<Pose34>& poses, double dt = 1.0) {
  io::TrajectoryTable t;
  t.poses = poses;
  for (std::size_t k = 0; k < poses.size(); ++k) t.stamps_s.push_back(static_cast<double>(k) * dt);
  return t;
}

TEST(RpeForEach, PathPairsNearestLengthWithinTolerance) {
  // Unit steps: from every i the pose 3 m further, while one exists.
  const auto pairs =
      SubsequencePairs(Line(std::vector<double>(6, 1.0)), {}, SubsequenceMode::kPath, 3.0, 0.3);
  ASSERT_EQ(pairs.size(), 4u);
  for (std::size_t i = 0; i < pairs.size(); ++i) EXPECT_EQ(pairs[i], IdPair(i, i + 3));
  // 0.5 m steps: 3.0 and 3.5 m are equally near 3.25 m; the binary search takes the left one.
  const auto fine =
      SubsequencePairs(Line(std::vector<double>(20, 0.5)), {}, SubsequenceMode::kPath, 3.25, 0.325);
  ASSERT_FALSE(fine.empty());
  EXPECT_EQ(fine.front(), IdPair(0, 6));
  EXPECT_TRUE(SubsequencePairs(Line({1.0, 1.0}), {}, SubsequenceMode::kPath, 5.0, 0.5).empty());
}

TEST(RpeForEach, AngleAndSpeedPairs) {
  // Absolute yaw 0, 10, 20, 30, 40 deg: 19.5 deg bins give ids 0, 2, 4 (arccos of the trace
  // is accurate to ~1e-7 deg only near 0, so a bin of exactly 20 would be a coin toss).
  const auto poses = Line({1, 1, 1, 1}, {0, 10, 20, 30, 40});
  EXPECT_EQ(SubsequencePairs(poses, {}, SubsequenceMode::kAngle, 19.5, 0.0),
            (std::vector<IdPair>{{0, 2}, {2, 4}}));
  // Steps of 1, 2, 1 m in 1 s each: speed 2 +- 0.5 keeps the middle step only.
  const auto line = Line({1, 2, 1});
  EXPECT_EQ(SubsequencePairs(line, {0, 1, 2, 3}, SubsequenceMode::kSpeed, 2.0, 0.5),
            (std::vector<IdPair>{{1, 2}}));
  EXPECT_EQ(
      SubsequencePairs(poses, {0, 1, 2, 3, 4}, SubsequenceMode::kAngularSpeed, 10.0, 1.0).size(),
      4u);
  EXPECT_EQ(test::Catch([&] {
              SubsequencePairs(line, {0, 1, 1, 2}, SubsequenceMode::kSpeed, 1, 1);
            }).kind(),
            core::ErrorKind::kInput);
  EXPECT_EQ(test::Catch([&] { SubsequencePairs(line, {}, SubsequenceMode::kSpeed, 1, 1); }).kind(),
            core::ErrorKind::kInvalidArgument);
}

TEST(RpeForEach, MeanOfRelativeErrorsPerBin) {
  // The estimate's steps are 10 % longer: every 2 m sub-sequence is 0.2 m too long.
  const auto ref = Table(Line(std::vector<double>(10, 1.0)));
  const auto est = Table(Line(std::vector<double>(10, 1.1)));
  RpeForEachOptions o;
  o.bins = {2.0, 4.0};
  o.rel_tols = {0.1, 0.1};
  const RpeForEachResult r = EvaluateRpeForEach(ref, est, o);
  ASSERT_EQ(r.bins.size(), 2u);
  EXPECT_EQ(r.bins[0].pairs, 9u);
  EXPECT_NEAR(r.Means()[0], 0.2, 1e-12);
  EXPECT_NEAR(r.Means()[1], 0.4, 1e-12);
  EXPECT_EQ(r.title,
            "mean RPE w.r.t. translation part\nfor different path sub-sequences\n"
            "(not aligned)");
  // Sim(3) alignment removes the scale error.
  o.alignment = AlignmentMode::kSim3;
  // (positions on a line are degenerate for Umeyama; the orientations fix the rotation about it)
  const RpeForEachResult aligned = EvaluateRpeForEach(ref, est, o);
  EXPECT_NEAR(aligned.Means()[0], 0.0, 1e-9);
  EXPECT_NEAR(aligned.Means()[1], 0.0, 1e-9);
  EXPECT_NE(RpeForEachToJson(r).find("\"2.0\": 0.19999"), std::string::npos) << RpeForEachToJson(r);
}

TEST(RpeForEach, RejectsBadRequests) {
  const auto t = Table(Line({1, 1, 1}));
  RpeForEachOptions o;
  EXPECT_EQ(test::Catch([&] { EvaluateRpeForEach(t, t, o); }).kind(),
            core::ErrorKind::kInvalidArgument);
  o.bins = {1.0, 2.0};
  o.rel_tols = {0.1};
  EXPECT_EQ(test::Catch([&] { EvaluateRpeForEach(t, t, o); }).kind(),
            core::ErrorKind::kInvalidArgument);
  o.bins = {50.0};
  const core::Error none = test::Catch([&] { EvaluateRpeForEach(t, t, o); });
  EXPECT_EQ(none.kind(), core::ErrorKind::kInput);
  EXPECT_NE(none.message().find("bin 50.0 (m) produced no sub-sequence"), std::string::npos);
  o.bins = {1.0};
  o.relation = PoseRelation::kFull;
  EXPECT_EQ(test::Catch([&] { EvaluateRpeForEach(t, t, o); }).kind(),
            core::ErrorKind::kInvalidArgument);
}

TEST(RpeForEach, TwoPassAssociation) {
  // Estimate stamps 0.004 and 0.006 both nearest to reference 0.0 (reference longer): the first
  // pass keeps reference 0 twice, the second maps both back to the estimate nearest to 0.0.
  const std::vector<double> ref = {0.0, 1.0, 2.0, 3.0};
  const std::vector<double> est = {0.004, 0.006, 2.0};
  const Association a = AssociateTwoPass(ref, est, {});
  EXPECT_EQ(a.ref_ids, (std::vector<std::size_t>{0, 0, 2}));
  EXPECT_EQ(a.est_ids, (std::vector<std::size_t>{0, 0, 2}));
  EXPECT_EQ(test::Catch([&] { AssociateTwoPass({0.0}, {5.0}, {}); }).kind(),
            core::ErrorKind::kInput);
}

}  // namespace
}  // namespace fieldslam::eval
