// Loop candidates by proximity (frontends/loop/proximity.hpp): the nearest stored keyframe by
// its current estimate, within the radius, up to the newest stamp allowed.
#include "frontends/loop/proximity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

namespace fieldslam {
namespace {

// Keyframes at x = 0, 1, ..., 9 m (stamp k s); keyframe 4 has no estimate, 5 a NaN one.
std::optional<core::SE3> PoseOf(core::Timestamp stamp) {
  const auto k = static_cast<int>(stamp / 1'000'000'000LL);
  if (k == 4) return std::nullopt;
  core::SE3 T;
  T.translation.x() = k == 5 ? std::numeric_limits<double>::quiet_NaN() : k;
  return T;
}

std::map<core::Timestamp, int> Stored() {
  std::map<core::Timestamp, int> out;
  for (int k = 0; k < 10; ++k) out[1'000'000'000LL * k] = k;
  return out;
}

TEST(Proximity, TheNearestByItsCurrentEstimateWithinTheRadius) {
  const auto stored = Stored();
  const auto near = frontends::loop::NearestWithin(stored, 9'000'000'000LL,
                                                   Eigen::Vector3d(7.2, 0.5, 0.0), 2.0, PoseOf);
  ASSERT_TRUE(near);
  EXPECT_EQ(near->first, 7'000'000'000LL);
  EXPECT_DOUBLE_EQ(near->second.translation.x(), 7.0);
  // Nothing within the radius, and a radius of 0: the search is off.
  EXPECT_FALSE(frontends::loop::NearestWithin(stored, 9'000'000'000LL,
                                              Eigen::Vector3d(20.0, 0.0, 0.0), 2.0, PoseOf));
  EXPECT_FALSE(frontends::loop::NearestWithin(stored, 9'000'000'000LL,
                                              Eigen::Vector3d(7.0, 0.0, 0.0), 0.0, PoseOf));
}

TEST(Proximity, KeyframesAfterTheNewestOrWithoutAFiniteEstimateAreSkipped) {
  const auto stored = Stored();
  const auto near = frontends::loop::NearestWithin(stored, 3'000'000'000LL,
                                                   Eigen::Vector3d(7.0, 0.0, 0.0), 5.0, PoseOf);
  ASSERT_TRUE(near);
  EXPECT_EQ(near->first, 3'000'000'000LL);
  const auto around_gap = frontends::loop::NearestWithin(
      stored, 9'000'000'000LL, Eigen::Vector3d(4.6, 0.0, 0.0), 0.8, PoseOf);
  EXPECT_FALSE(around_gap);  // 4 has no estimate, 5 a NaN one
}

}  // namespace
}  // namespace fieldslam
