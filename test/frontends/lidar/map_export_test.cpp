// Map export: LidarOdometry::MapPoints() written through io::WritePointMap (PCD, PLY) and read
// back with io::ReadPointCloud.
#include <gtest/gtest.h>

#include "frontends/lidar/lidar_odometry.hpp"
#include "io/point_cloud_io.hpp"
#include "io/point_map_io.hpp"
#include "test/frontends/lidar/lidar_test_support.hpp"
#include "test/support/data.hpp"

namespace fieldslam::frontends::lidar {
namespace {

TEST(MapExport, LocalMapRoundTripsThroughPcdAndPly) {
  const testing::Scene scene = testing::Courtyard();
  LidarOdometry odometry(LidarOdometryOptions{});
  for (int k = 0; k < 4; ++k) {
    const OdometryResult r = odometry.RegisterScan(testing::SimulateScan(
        scene, testing::Pose(-10 + 0.5 * k, 0, 2.0 * k), {}, k * 100'000'000LL));
    ASSERT_NE(r.status, ScanStatus::kPoorFit) << r.note;
  }
  const std::vector<Eigen::Vector3d> map = odometry.MapPoints();
  ASSERT_GT(map.size(), 1000u);
  EXPECT_EQ(map.size(), odometry.local_map().voxels().NumPoints());
  const std::string dir = test::MakeTempDir("lidar_map_export");
  for (const char* name : {"map.pcd", "map.ply"}) {
    io::WritePointMap(dir + "/" + name, map);
    const core::LidarScan back = io::ReadPointCloud(dir + "/" + name).scan;
    ASSERT_EQ(back.points.size(), map.size()) << name;
    for (std::size_t i = 0; i < map.size(); ++i) {
      // The voxel map stores float points: the float32 files hold them exactly.
      ASSERT_EQ(back.points[i].position.cast<double>(), map[i]) << name << " point " << i;
    }
  }
}

}  // namespace
}  // namespace fieldslam::frontends::lidar
