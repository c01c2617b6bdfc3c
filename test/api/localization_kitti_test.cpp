// Localization-only mode on real data (docs/LOCALIZATION.md): KITTI 00 frames 0-5 mapped with
// configs/lidar_only.yaml through api::System, then the same scans localized in reverse order
// on the saved map from a start 2 m and 10 deg off: every frame within 5 cm / 0.2 deg of the
// mapping run's pose, and the map file unchanged.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "api/system.hpp"
#include "core/units.hpp"
#include "io/file_bytes.hpp"
#include "test/support/data.hpp"

namespace fieldslam {
namespace {

std::string Config() {
  return std::string(FIELDSLAM_TEST_SOURCE_DIR) + "/../configs/lidar_only.yaml";
}

std::vector<std::shared_ptr<const core::LidarScan>> Scans() {
  api::Recording recording(test::SharedDataPath("kitti_scans"), Config());
  std::vector<std::shared_ptr<const core::LidarScan>> out;
  while (auto m = recording.Next())
    if (const auto* s = std::get_if<std::shared_ptr<const core::LidarScan>>(&*m)) out.push_back(*s);
  return out;
}

api::SystemOptions Options(std::vector<std::string> overrides) {
  api::SystemOptions o;
  o.config = Config();
  o.calibration = api::Recording(test::SharedDataPath("kitti_scans"), Config()).calibration();
  o.overrides = std::move(overrides);
  return o;
}

std::string Fixed(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.6f", v);
  return b;
}

TEST(LocalizeKitti, ReverseScansOnTheSavedMapFromAStartTwoMetresAndTenDegreesOff) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti_scans/000000.bin");
  const auto scans = Scans();
  ASSERT_EQ(scans.size(), 6u);
  const std::string dir = ::testing::TempDir() + "/localize_kitti_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string map = dir + "/map.fsmap";

  api::System mapping(Options({}));
  for (const auto& s : scans) mapping.Push(s);
  mapping.Finish();
  mapping.SaveMap(map);
  const core::Trajectory mapped = mapping.Trajectory();
  ASSERT_EQ(mapped.size(), 6u);
  const std::string map_bytes = io::ReadFileBytes(map);

  // Start at frame 5's pose moved 2 m sideways-forward and turned 10 deg about z.
  const core::SE3& last = mapped.back().T_world_body;
  const Eigen::Vector3d offset(1.2, 1.6, 0.0);  // 2 m
  const Eigen::Vector3d p = last.translation + offset;
  const Eigen::Vector3d rpy = last.rotation.toRotationMatrix().eulerAngles(2, 1, 0);
  const double yaw = core::RadToDeg(rpy[0]) + 10.0, pitch = core::RadToDeg(rpy[1]),
               roll = core::RadToDeg(rpy[2]);
  const std::string start = "lidar_frontend.localization.initial_pose=[" + Fixed(p.x()) + "," +
                            Fixed(p.y()) + "," + Fixed(p.z()) + "," + Fixed(roll) + "," +
                            Fixed(pitch) + "," + Fixed(yaw) + "]";
  api::System localizing(Options({"estimator.mode=localize", "estimator.map=" + map, start}));
  // The scans in reverse order, stamped forward at the recording's rate.
  for (std::size_t k = 0; k < scans.size(); ++k) {
    auto scan = std::make_shared<core::LidarScan>(*scans[scans.size() - 1 - k]);
    scan->stamp_ns = scans[k]->stamp_ns;
    localizing.Push(std::shared_ptr<const core::LidarScan>(scan));
  }
  localizing.Finish();
  const core::Trajectory localized = localizing.Trajectory();
  ASSERT_EQ(localized.size(), 6u);
  double worst_cm = 0.0, worst_deg = 0.0;
  for (std::size_t k = 0; k < localized.size(); ++k) {
    const core::SE3& truth = mapped[mapped.size() - 1 - k].T_world_body;
    const core::SE3 e = truth.Inverse() * localized[k].T_world_body;
    worst_cm = std::max(worst_cm, 100.0 * e.translation.norm());
    worst_deg = std::max(worst_deg, core::RadToDeg(Eigen::AngleAxisd(e.rotation).angle()));
  }
  std::printf("KITTI 00 0-5 localized in reverse from 2 m / 10 deg off: worst %.2f cm, %.3f deg\n",
              worst_cm, worst_deg);
  EXPECT_LT(worst_cm, 5.0);
  EXPECT_LT(worst_deg, 0.2);
  localizing.SaveMap(dir + "/after.fsmap");
  EXPECT_EQ(io::ReadFileBytes(dir + "/after.fsmap"), map_bytes) << "the map grew";
}

}  // namespace
}  // namespace fieldslam
