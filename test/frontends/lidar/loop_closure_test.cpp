// LoopCloser (frontends/lidar/loop_closure.hpp): a keyframe that comes back to a place its
// earlier keyframes passed is registered against their submap from the estimates' guess.
#include "frontends/lidar/loop_closure.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <future>
#include <limits>
#include <map>

#include "test/frontends/lidar/lidar_test_support.hpp"

namespace fieldslam::frontends::lidar {
namespace {

using testing::Corridor;
using testing::Courtyard;
using testing::Pose;
using testing::Positions;
using testing::RotationErrorDeg;
using testing::SensorModel;
using testing::SimulateScan;
using testing::TranslationError;

constexpr core::Timestamp kSecond = 1000000000;

/// A planar offset (m, deg) to apply on the right of a pose.
core::SE3 Offset(double dx, double dy, double yaw_deg) {
  return core::SE3(
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(dx, dy, 0.0));
}

/// A first pass of keyframes every second along x (sensor = body), a stored map of poses.
struct Pass {
  LoopCloser closer;
  std::map<core::Timestamp, core::SE3> poses;
  explicit Pass(const LoopClosureOptions& o) : closer(o, 0.05) {}
  LoopCloser::PoseOf PoseOf() const {
    return [this](core::Timestamp t) -> std::optional<core::SE3> {
      const auto it = poses.find(t);
      if (it == poses.end()) return std::nullopt;
      return it->second;
    };
  }
  void Add(const testing::Scene& scene, core::Timestamp stamp, const core::SE3& truth,
           const core::SE3& estimate) {
    SensorModel model;
    model.rings = 16;
    model.azimuths = 900;
    model.min_elevation_deg = -15.0;
    model.max_elevation_deg = 15.0;
    closer.AddKeyframe(stamp, Positions(SimulateScan(scene, truth, model, stamp)));
    poses[stamp] = estimate;
  }
};

/// The first pass: keyframes k = 0..20 at one a second along x from -10 m, turning `yaw_step`
/// deg per keyframe, estimated exactly.
void FlyFirstPass(const testing::Scene& scene, double yaw_step_deg, Pass* pass) {
  for (int k = 0; k <= 20; ++k) {
    const core::SE3 T = Pose(-10.0 + k, 0.0, yaw_step_deg * k);
    pass->Add(scene, k * kSecond, T, T);
  }
}

LoopClosureOptions Enabled() {
  LoopClosureOptions o;
  o.enabled = true;
  o.min_interval_s = 0.0;
  return o;
}

TEST(LoopCloser, ClosesARevisitFromAnOffsetGuess) {
  const testing::Scene scene = Courtyard();
  Pass pass(Enabled());
  FlyFirstPass(scene, 2.0, &pass);
  // Back 80 s later near the keyframe at x = 0, the estimate 0.6 m and 3 deg off.
  const core::SE3 truth = Pose(0.3, -0.8, 200.0);
  const core::SE3 guess = truth * Offset(0.5, -0.3, 3.0);
  pass.Add(scene, 100 * kSecond, truth, guess);
  const LoopAttempt a = pass.closer.Detect(100 * kSecond, pass.PoseOf());
  ASSERT_TRUE(a.tried);
  EXPECT_TRUE(a.accepted) << a.reason;
  EXPECT_EQ(a.constraint.from_ns, 10 * kSecond);
  EXPECT_EQ(a.constraint.to_ns, 100 * kSecond);
  const core::SE3 expected = pass.poses.at(10 * kSecond).Inverse() * truth;
  EXPECT_LT(TranslationError(a.constraint.T_from_to, expected), 0.03);
  EXPECT_LT(RotationErrorDeg(a.constraint.T_from_to, expected), 0.2);
  EXPECT_GT(a.correction_m, 0.4);
  EXPECT_GT(a.inlier_ratio, 0.8);
  // A courtyard constrains every translation (a weak roll/pitch mode of the 16-ring sensor may
  // be held): the translation block is positive definite.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(
      a.constraint.information.topLeftCorner<3, 3>());
  EXPECT_GT(eig.eigenvalues().minCoeff(), 1.0);
}

// LidarFrontend's background mode: Prepare on the scan's thread, Solve on a worker while the
// closer goes on storing keyframes; the result is Detect's, bit for bit.
TEST(LoopCloser, AJobSolvedOnAnotherThreadWhileKeyframesArriveGivesDetectsResult) {
  const testing::Scene scene = Courtyard();
  Pass here(Enabled()), worker(Enabled());
  FlyFirstPass(scene, 2.0, &here);
  FlyFirstPass(scene, 2.0, &worker);
  const core::SE3 truth = Pose(0.3, -0.8, 200.0);
  const core::SE3 guess = truth * Offset(0.5, -0.3, 3.0);
  here.Add(scene, 100 * kSecond, truth, guess);
  worker.Add(scene, 100 * kSecond, truth, guess);
  const LoopAttempt expected = here.closer.Detect(100 * kSecond, here.PoseOf());
  std::optional<LoopJob> job = worker.closer.Prepare(100 * kSecond, worker.PoseOf());
  ASSERT_TRUE(job.has_value());
  EXPECT_EQ(job->from_ns, 10 * kSecond);
  // Within min_interval_s of the attempt: no second job.
  LoopClosureOptions rate_limited = Enabled();
  rate_limited.min_interval_s = 5.0;
  Pass limited(rate_limited);
  FlyFirstPass(scene, 2.0, &limited);
  limited.Add(scene, 100 * kSecond, truth, guess);
  limited.Add(scene, 101 * kSecond, truth, guess);
  ASSERT_TRUE(limited.closer.Prepare(100 * kSecond, limited.PoseOf()).has_value());
  EXPECT_FALSE(limited.closer.Prepare(101 * kSecond, limited.PoseOf()).has_value());

  std::future<LoopAttempt> pending =
      std::async(std::launch::async, [&worker, &job] { return worker.closer.Solve(*job); });
  for (int k = 101; k <= 110; ++k)
    worker.Add(scene, k * kSecond, Pose(0.3 + 0.5 * (k - 100), -0.8, 200.0), guess);
  const LoopAttempt a = pending.get();
  ASSERT_TRUE(a.tried);
  EXPECT_TRUE(a.accepted) << a.reason;
  EXPECT_EQ(a.constraint.from_ns, expected.constraint.from_ns);
  EXPECT_EQ(a.constraint.to_ns, expected.constraint.to_ns);
  EXPECT_EQ(a.constraint.T_from_to.translation, expected.constraint.T_from_to.translation);
  EXPECT_EQ(a.constraint.T_from_to.rotation.coeffs(),
            expected.constraint.T_from_to.rotation.coeffs());
  EXPECT_EQ(a.constraint.information, expected.constraint.information);
  EXPECT_EQ(a.inlier_ratio, expected.inlier_ratio);
}

TEST(LoopCloser, LooksOnlyAtKeyframesOldEnoughAndNearEnough) {
  const testing::Scene scene = Courtyard();
  LoopClosureOptions o = Enabled();
  o.min_age_s = 30.0;
  Pass pass(o);
  FlyFirstPass(scene, 0.0, &pass);
  // 25 s after the first keyframe: all candidates are younger than 30 s.
  pass.Add(scene, 25 * kSecond, Pose(0, 0, 0), Pose(0, 0, 0));
  EXPECT_FALSE(pass.closer.Detect(25 * kSecond, pass.PoseOf()).tried);
  // Old enough, but the estimate is 40 m from every earlier keyframe.
  pass.Add(scene, 60 * kSecond, Pose(0, 0, 0), Pose(0, 40, 0));
  EXPECT_FALSE(pass.closer.Detect(60 * kSecond, pass.PoseOf()).tried);
  // Old enough and near: tried (the keyframes up to 30 s back).
  pass.Add(scene, 61 * kSecond, Pose(0, 0, 0), Pose(0, 0, 0));
  const LoopAttempt a = pass.closer.Detect(61 * kSecond, pass.PoseOf());
  EXPECT_TRUE(a.tried);
  EXPECT_TRUE(a.accepted) << a.reason;
  EXPECT_LE(a.constraint.from_ns, 31 * kSecond);
}

TEST(LoopCloser, RejectsAClosureThatMovesTheGuessTooFar) {
  const testing::Scene scene = Courtyard();
  LoopClosureOptions o = Enabled();
  o.max_correction_m = 0.1;
  Pass pass(o);
  FlyFirstPass(scene, 0.0, &pass);
  const core::SE3 truth = Pose(0.2, 0.5, 180.0);
  pass.Add(scene, 100 * kSecond, truth, truth * Offset(0.5, 0.0, 0.0));
  const LoopAttempt a = pass.closer.Detect(100 * kSecond, pass.PoseOf());
  ASSERT_TRUE(a.tried);
  EXPECT_FALSE(a.accepted);
  EXPECT_NE(a.reason.find("moved the guess"), std::string::npos) << a.reason;
}

TEST(LoopCloser, HandsOutNothingAlongACorridorAxis) {
  // Along a corridor the earlier pass cannot tell where along the axis the sensor is: that
  // mode keeps the guess and gets no information; across it the closure measures.
  const testing::Scene scene = Corridor();
  Pass pass(Enabled());
  FlyFirstPass(scene, 0.0, &pass);
  const core::SE3 truth = Pose(0.0, 0.4, 180.0);
  pass.Add(scene, 100 * kSecond, truth, truth * Offset(0.0, 0.3, 0.0));
  const LoopAttempt a = pass.closer.Detect(100 * kSecond, pass.PoseOf());
  ASSERT_TRUE(a.tried);
  ASSERT_TRUE(a.accepted) << a.reason;
  const core::Matrix6d& I = a.constraint.information;
  // The factor's translation residual is in the earlier keyframe's frame (x = the axis).
  EXPECT_LT(I(0, 0), 1e-4 * I(1, 1));  // measured 7e-6
  const core::SE3 expected = pass.poses.at(a.constraint.from_ns).Inverse() * truth;
  EXPECT_LT(std::abs(a.constraint.T_from_to.translation.y() - expected.translation.y()), 0.03);
}

TEST(LoopCloser, DisabledOrUnknownKeyframesDoNothing) {
  const testing::Scene scene = Courtyard();
  LoopClosureOptions o = Enabled();
  o.enabled = false;
  Pass pass(o);
  FlyFirstPass(scene, 0.0, &pass);
  pass.Add(scene, 100 * kSecond, Pose(5, 0, 0), Pose(5, 0, 0));
  EXPECT_FALSE(pass.closer.Detect(100 * kSecond, pass.PoseOf()).tried);
  Pass on(Enabled());
  EXPECT_FALSE(on.closer.Detect(100 * kSecond, on.PoseOf()).tried);  // never stored
}

TEST(LoopCloser, NeverClosesWithItselfOrThroughNonFinitePoses) {
  const testing::Scene scene = Courtyard();
  LoopClosureOptions o = Enabled();
  o.min_age_s = 0.0;
  Pass pass(o);
  FlyFirstPass(scene, 0.0, &pass);
  // A neighbour with a broken estimate is left out of the submap, not a crash.
  pass.poses[9 * kSecond].translation.x() = std::numeric_limits<double>::quiet_NaN();
  const LoopAttempt a = pass.closer.Detect(20 * kSecond, pass.PoseOf());
  ASSERT_TRUE(a.tried);
  EXPECT_LT(a.constraint.from_ns, a.constraint.to_ns);
  EXPECT_TRUE(a.constraint.information.allFinite());
  // A new keyframe whose own estimate is not finite is not looked up at all.
  pass.Add(scene, 100 * kSecond, Pose(0, 0, 0), Pose(0, 0, 0));
  pass.poses[100 * kSecond].rotation.w() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(pass.closer.Detect(100 * kSecond, pass.PoseOf()).tried);
}

TEST(LoopCloser, ForgetsTheOldestKeyframesBeyondItsPointBudget) {
  const testing::Scene scene = Courtyard();
  LoopClosureOptions o = Enabled();
  o.max_stored_points = 1000;  // fewer than one courtyard keyframe holds
  Pass capped(o);
  FlyFirstPass(scene, 0.0, &capped);
  EXPECT_EQ(capped.closer.size(), 1u);  // the newest is always kept
  EXPECT_EQ(capped.closer.forgotten(), 20u);
  // The forgotten places are not closed against any more.
  capped.Add(scene, 100 * kSecond, Pose(-10, 0, 0), Pose(-10, 0, 0));
  EXPECT_FALSE(capped.closer.Detect(100 * kSecond, capped.PoseOf()).tried);
}

}  // namespace
}  // namespace fieldslam::frontends::lidar
