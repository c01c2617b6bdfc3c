// mappers/terrain/direct_georeference.hpp: eq. 1 of the DSM paper (lever arm, boresight, the
// body pose at each return's firing time) and the ENU -> UTM step.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/error.hpp"
#include "mappers/terrain/direct_georeference.hpp"

namespace fieldslam::mappers::terrain {
namespace {

constexpr double kPi = 3.14159265358979323846;

core::SE3 Yaw(double deg, const Eigen::Vector3d& t) {
  return core::SE3(
      Eigen::Quaterniond(Eigen::AngleAxisd(deg * kPi / 180.0, Eigen::Vector3d::UnitZ())), t);
}

TEST(TerrainGeoreference, LeverArmBoresightAndFiringTime) {
  // Body moves 10 m/s east, turns 90 deg in 1 s; the LiDAR sits 1 m ahead, rolled 180 deg.
  const std::vector<StampedPose> trajectory = {{0, Yaw(0, {0, 0, 5})},
                                               {1'000'000'000, Yaw(90, {10, 0, 5})}};
  const core::SE3 T_body_lidar(Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX())),
                               {1, 0, 0});
  core::LidarScan scan;
  scan.stamp_ns = 0;
  scan.points.resize(3);
  scan.points[0].position = {0, 0, 2};  // at t = 0: straight down 2 m below the LiDAR
  scan.points[1].position = {0, 0, 2};
  scan.points[1].time_offset_ns = 500'000'000;    // halfway: 45 deg, 5 m east
  scan.points[2].time_offset_ns = 2'000'000'000;  // after the trajectory
  const GeoreferencedPoints g = DirectGeoreference(scan, trajectory, T_body_lidar);
  ASSERT_EQ(g.points.size(), 2u);
  EXPECT_EQ(g.outside_trajectory, 1u);
  EXPECT_TRUE(g.points[0].isApprox(Eigen::Vector3d(1, 0, 3), 1e-12)) << g.points[0].transpose();
  const double c = std::sqrt(0.5);
  EXPECT_TRUE(g.points[1].isApprox(Eigen::Vector3d(5 + c, c, 3), 1e-9)) << g.points[1].transpose();
}

TEST(TerrainGeoreference, RejectsBadTrajectoriesAndGoesToUtm) {
  core::LidarScan scan;
  scan.points.resize(1);
  EXPECT_THROW(DirectGeoreference(scan, {}, core::SE3()), core::Error);
  EXPECT_THROW(DirectGeoreference(scan, {{5, core::SE3()}, {1, core::SE3()}}, core::SE3()),
               core::Error);
  const core::Geodetic origin{48.0, 11.0, 500.0};
  core::UtmPosition zone;
  const auto utm = ToUtmPoints({{0, 0, 0}, {100, 0, 0}}, origin, &zone);
  EXPECT_EQ(zone.zone, 32);
  EXPECT_NEAR(utm[0].x(), zone.easting_m, 1e-6);
  EXPECT_NEAR((utm[1] - utm[0]).head<2>().norm(), 100.0 * 0.9996, 0.1);  // UTM scale ~ 0.9996
}

}  // namespace
}  // namespace fieldslam::mappers::terrain
