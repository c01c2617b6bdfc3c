#include "core/geodesy.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace fieldslam::core {
namespace {

TEST(Geodesy, EnuRoundTripAndScale) {
  const Geodetic origin{48.9843445, 8.3929283, 116.4};  // KITTI's Karlsruhe
  const LocalEnuFrame frame(origin);
  EXPECT_LT(frame.ToEnu(origin).norm(), 1e-9);
  // 0.001 degree of latitude is about 111.2 m north.
  const Eigen::Vector3d north =
      frame.ToEnu({origin.latitude_deg + 0.001, origin.longitude_deg, origin.altitude_m});
  EXPECT_NEAR(north.y(), 111.2, 0.2);
  EXPECT_NEAR(north.x(), 0.0, 1e-6);
  const Geodetic back = frame.ToGeodetic(Eigen::Vector3d(120.0, -45.0, 3.0));
  EXPECT_LT((frame.ToEnu(back) - Eigen::Vector3d(120.0, -45.0, 3.0)).norm(), 1e-8);
  LocalEnuFrame copy = frame;
  EXPECT_LT((copy.ToEnu(back) - frame.ToEnu(back)).norm(), 1e-12);
}

TEST(Geodesy, UtmZoneAndRoundTrip) {
  const Geodetic g{48.9843445, 8.3929283, 116.4};
  const UtmPosition u = ToUtm(g);
  EXPECT_EQ(u.zone, 32);
  EXPECT_TRUE(u.northern);
  const Geodetic b = FromUtm(u);
  EXPECT_NEAR(b.latitude_deg, g.latitude_deg, 1e-9);
  EXPECT_NEAR(b.longitude_deg, g.longitude_deg, 1e-9);
}

TEST(Geodesy, RejectsInvalidCoordinates) {
  EXPECT_THROW(LocalEnuFrame(Geodetic{95.0, 0.0, 0.0}), Error);
  const LocalEnuFrame frame(Geodetic{0, 0, 0});
  EXPECT_THROW(frame.ToEnu(Geodetic{std::nan(""), 0, 0}), Error);
}

}  // namespace
}  // namespace fieldslam::core
