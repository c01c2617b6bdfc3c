// The estimator's keyframe policy (backends/keyframe_policy.hpp): a proposal is refused inside
// keyframe_min_interval_s, accepted from keyframe_max_interval_s on, and in between accepted on
// enough predicted translation or rotation (or without a prediction); a keyframe is forced after
// keyframe_max_interval_s, twice that with a frame-reporting frontend.
#include "backends/keyframe_policy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

namespace fieldslam::backends {
namespace {

constexpr core::Timestamp kMs = 1'000'000;

core::NavState Last() {
  core::NavState s;
  s.stamp_ns = 10'000 * kMs;
  s.T_world_body = core::SE3(Eigen::Matrix3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())),
                             Eigen::Vector3d(1.0, 2.0, 3.0));
  return s;
}

EstimatorOptions Options() {
  EstimatorOptions o;
  o.keyframe_min_translation_m = 0.5;
  o.keyframe_min_rotation_deg = 5.0;
  o.keyframe_max_interval_s = 1.0;
  o.keyframe_min_interval_s = 0.1;
  return o;
}

/// A prediction `metres` along x and `deg` about z from Last().
auto Moved(double metres, double deg) {
  return [metres, deg](core::Timestamp) -> std::optional<core::SE3> {
    const core::SE3 last = Last().T_world_body;
    return core::SE3(
        last.rotation * Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()),
        last.translation + Eigen::Vector3d(metres, 0.0, 0.0));
  };
}

TEST(KeyframePolicy, TimeAloneDecidesOutsideTheIntervalWithoutAskingForAPrediction) {
  const EstimatorOptions o = Options();
  int asked = 0;
  const auto counting = [&asked](core::Timestamp) -> std::optional<core::SE3> {
    ++asked;
    return Last().T_world_body;  // not moved at all
  };
  const core::Timestamp t0 = Last().stamp_ns;
  EXPECT_FALSE(AcceptKeyframeProposal(o, Last(), t0 + 99 * kMs, Moved(10.0, 90.0)))
      << "inside keyframe_min_interval_s: refused however far it moved";
  EXPECT_TRUE(AcceptKeyframeProposal(o, Last(), t0 + 1000 * kMs, counting))
      << "at keyframe_max_interval_s: accepted without motion";
  EXPECT_TRUE(AcceptKeyframeProposal(o, Last(), t0 + 5000 * kMs, counting));
  EXPECT_EQ(asked, 0);
  EXPECT_FALSE(AcceptKeyframeProposal(o, Last(), t0 + 100 * kMs, counting))
      << "at keyframe_min_interval_s, unmoved: refused";
  EXPECT_EQ(asked, 1);
}

TEST(KeyframePolicy, InBetweenEnoughTranslationOrRotationAccepts) {
  const EstimatorOptions o = Options();
  const core::Timestamp t = Last().stamp_ns + 500 * kMs;
  EXPECT_FALSE(AcceptKeyframeProposal(o, Last(), t, Moved(0.49, 4.9)));
  EXPECT_TRUE(AcceptKeyframeProposal(o, Last(), t, Moved(0.5, 0.0))) << "0.5 m: on the bound";
  EXPECT_TRUE(AcceptKeyframeProposal(o, Last(), t, Moved(0.0, 5.01))) << "5.01 deg";
  EXPECT_TRUE(AcceptKeyframeProposal(o, Last(), t, Moved(0.0, -6.0))) << "either direction";
  EXPECT_TRUE(AcceptKeyframeProposal(o, Last(), t, Moved(-0.7, 0.0)));
  EXPECT_TRUE(AcceptKeyframeProposal(o, Last(), t, [](core::Timestamp) -> std::optional<core::SE3> {
    return std::nullopt;
  })) << "no prediction (no motion model): accepted";
}

TEST(KeyframePolicy, ZeroThresholdsMakeEveryProposalAKeyframe) {
  EstimatorOptions o = Options();
  o.keyframe_min_translation_m = 0.0;  // configs/lidar_inertial*.yaml: every scan a keyframe
  o.keyframe_min_interval_s = 0.0;
  EXPECT_TRUE(AcceptKeyframeProposal(o, Last(), Last().stamp_ns + kMs, Moved(0.0, 0.0)));
}

TEST(KeyframePolicy, AKeyframeIsForcedAfterTheMaxIntervalTwiceThatWithFrames) {
  EstimatorOptions o = Options();
  o.keyframe_max_interval_s = 0.5;
  EXPECT_DOUBLE_EQ(ForcedKeyframeAfterS(o, false), 0.5);
  EXPECT_DOUBLE_EQ(ForcedKeyframeAfterS(o, true), 1.0);
}

}  // namespace
}  // namespace fieldslam::backends
