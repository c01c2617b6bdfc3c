// api/system.hpp compiles alone: it is the first and only fieldslam include of this file.
#include <gtest/gtest.h>

#include "api/system.hpp"

namespace fieldslam {
namespace {

TEST(SystemHeader, CompilesAloneAndNamesEveryStatus) {
  EXPECT_STREQ(api::ToString(api::TrackingStatus::kInitializing), "initializing");
  EXPECT_STREQ(api::ToString(api::TrackingStatus::kTracking), "tracking");
  EXPECT_STREQ(api::ToString(api::TrackingStatus::kDegenerate), "degenerate");
  EXPECT_STREQ(api::ToString(api::TrackingStatus::kLost), "lost");
  const api::LatestState s;
  EXPECT_EQ(s.status, api::TrackingStatus::kInitializing);
  EXPECT_EQ(s.keyframe_id, -1);
}

}  // namespace
}  // namespace fieldslam
