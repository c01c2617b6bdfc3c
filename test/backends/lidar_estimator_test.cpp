// The LiDAR frontend through the estimator on real scans (KITTI 00 frames 0-5 as a plain scan
// folder): every scan gets a pose, and the window keeps the odometry's per-frame
// motion (the backend must not bend a chain that nothing contradicts).
#include <gtest/gtest.h>

#include <cstdio>

#include "frontends/lidar/lidar_odometry.hpp"
#include "io/dataset.hpp"
#include "test/backends/run_support.hpp"
#include "test/support/data.hpp"

namespace fieldslam {
namespace {

TEST(LidarEstimator, KittiScansKeepTheOdometryMotion) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti_scans/000000.bin");
  const std::string dir = test::SharedDataPath("kitti_scans");
  const std::string config = std::string(FIELDSLAM_TEST_SOURCE_DIR) + "/../configs/lidar_only.yaml";
  const auto run = test::RunConfig(config, dir);
  ASSERT_EQ(run.trajectory.size(), 6u);

  // The same scans through LidarOdometry alone, with the same options.
  const auto options =
      core::LoadConfigSection<frontends::lidar::LidarOdometryOptions>(config, "lidar");
  frontends::lidar::LidarOdometry odometry(options);
  auto source =
      io::OpenDataset(dir, core::LoadConfigSection<io::DatasetOptions>(config, "dataset"));
  std::vector<core::SE3> alone;
  while (auto m = source->Next())
    if (const auto* s = std::get_if<std::shared_ptr<const core::LidarScan>>(&*m))
      alone.push_back(odometry.RegisterScan(**s).T_map_scan);
  ASSERT_EQ(alone.size(), 6u);
  double worst_mm = 0.0, path = 0.0;
  for (std::size_t k = 1; k < alone.size(); ++k) {
    const core::SE3 a = alone[k - 1].Inverse() * alone[k];
    const core::SE3 e =
        run.trajectory[k - 1].T_world_body.Inverse() * run.trajectory[k].T_world_body;
    worst_mm = std::max(worst_mm, 1000.0 * (a.translation - e.translation).norm());
    path += e.translation.norm();
  }
  std::printf(
      "KITTI scans through the estimator: %.2f m travelled, per-frame motion within %.3f mm "
      "of LidarOdometry alone\n",
      path, worst_mm);
  EXPECT_LT(worst_mm, 1.0);
  EXPECT_GT(path, 3.0);
}

}  // namespace
}  // namespace fieldslam
