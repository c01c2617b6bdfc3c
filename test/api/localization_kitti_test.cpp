// Localization-only mode on real data (docs/LOCALIZATION.md): KITTI 00 frames 0-5 mapped with
// configs/lidar_only.yaml through api::System, then the same scans localized in reverse order
// on the saved map from a start 2 m and 10 deg off: every frame within 5 cm / 0.2 deg of the
// mapping run's pose, and the map file unchanged. The same for stereo: KITTI 06 frames 0-50
// with configs/kitti_stereo.yaml, the frames localized in reverse on the map's keyframe
// features; and held out: the even frames mapped, the odd ones (other images, 1.2 m from the
// nearest mapped one) localized on that map, against KITTI's ground truth.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "api/system.hpp"
#include "core/units.hpp"
#include "io/file_bytes.hpp"
#include "io/trajectory_io.hpp"
#include "test/support/data.hpp"

namespace fieldslam {
namespace {

std::string Config(const std::string& name) {
  return std::string(FIELDSLAM_TEST_SOURCE_DIR) + "/../configs/" + name;
}

template <class T>
std::vector<std::shared_ptr<const T>> Read(const std::string& dataset, const std::string& config) {
  api::Recording recording(test::SharedDataPath(dataset), config);
  std::vector<std::shared_ptr<const T>> out;
  while (auto m = recording.Next())
    if (const auto* s = std::get_if<std::shared_ptr<const T>>(&*m)) out.push_back(*s);
  return out;
}

api::SystemOptions Options(const std::string& dataset, const std::string& config,
                           std::vector<std::string> overrides) {
  api::SystemOptions o;
  o.config = config;
  o.calibration = api::Recording(test::SharedDataPath(dataset), config).calibration();
  o.overrides = std::move(overrides);
  return o;
}

std::string Fixed(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.6f", v);
  return b;
}

// `key`=[x y z roll pitch yaw]: `pose` moved 2 m sideways-forward and turned 10 deg about z.
std::string StartOff(const std::string& key, const core::SE3& pose) {
  const Eigen::Vector3d offset(1.2, 1.6, 0.0);  // 2 m
  const Eigen::Vector3d p = pose.translation + offset;
  const Eigen::Vector3d rpy = pose.rotation.toRotationMatrix().eulerAngles(2, 1, 0);
  const double yaw = core::RadToDeg(rpy[0]) + 10.0, pitch = core::RadToDeg(rpy[1]),
               roll = core::RadToDeg(rpy[2]);
  return key + "=[" + Fixed(p.x()) + "," + Fixed(p.y()) + "," + Fixed(p.z()) + "," + Fixed(roll) +
         "," + Fixed(pitch) + "," + Fixed(yaw) + "]";
}

// Maps `data` with `config`, localizes it in reverse order on the saved map from 2 m / 10 deg
// off the last mapped pose (`start_key`), and checks every pose against the mapping run's.
template <class T>
void MapThenLocalizeInReverse(const std::string& dataset, const std::string& config,
                              const std::string& start_key, const char* what) {
  const auto data = Read<T>(dataset, config);
  ASSERT_GE(data.size(), 2u);
  const std::string dir = ::testing::TempDir() + "/localize_" + std::to_string(::getpid()) + "_" +
                          std::filesystem::path(config).stem().string();
  std::filesystem::create_directories(dir);
  const std::string map = dir + "/map.fsmap";

  api::System mapping(Options(dataset, config, {}));
  for (const auto& s : data) mapping.Push(s);
  mapping.Finish();
  mapping.SaveMap(map);
  const core::Trajectory mapped = mapping.Trajectory();
  ASSERT_EQ(mapped.size(), data.size());
  const std::string map_bytes = io::ReadFileBytes(map);

  api::System localizing(Options(dataset, config,
                                 {"estimator.mode=localize", "estimator.map=" + map,
                                  StartOff(start_key, mapped.back().T_world_body)}));
  // The data in reverse order, stamped forward at the recording's rate.
  for (std::size_t k = 0; k < data.size(); ++k) {
    auto m = std::make_shared<T>(*data[data.size() - 1 - k]);
    m->stamp_ns = data[k]->stamp_ns;
    localizing.Push(std::shared_ptr<const T>(m));
  }
  localizing.Finish();
  const core::Trajectory localized = localizing.Trajectory();
  ASSERT_EQ(localized.size(), data.size());
  double worst_cm = 0.0, worst_deg = 0.0;
  for (std::size_t k = 0; k < localized.size(); ++k) {
    const core::SE3& truth = mapped[mapped.size() - 1 - k].T_world_body;
    const core::SE3 e = truth.Inverse() * localized[k].T_world_body;
    worst_cm = std::max(worst_cm, 100.0 * e.translation.norm());
    worst_deg = std::max(worst_deg, core::RadToDeg(Eigen::AngleAxisd(e.rotation).angle()));
  }
  std::printf("%s localized in reverse from 2 m / 10 deg off: worst %.2f cm, %.3f deg\n", what,
              worst_cm, worst_deg);
  EXPECT_LT(worst_cm, 5.0);
  EXPECT_LT(worst_deg, 0.2);
  const auto quality = localizing.Latest().localization;
  ASSERT_TRUE(quality.has_value());
  EXPECT_TRUE(quality->good);
  EXPECT_GT(quality->inlier_ratio, 0.5);
  localizing.SaveMap(dir + "/after.fsmap");
  EXPECT_EQ(io::ReadFileBytes(dir + "/after.fsmap"), map_bytes) << "the map grew";
}

TEST(LocalizeKitti, ReverseScansOnTheSavedMapFromAStartTwoMetresAndTenDegreesOff) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti_scans/000000.bin");
  MapThenLocalizeInReverse<core::LidarScan>("kitti_scans", Config("lidar_only.yaml"),
                                            "lidar_frontend.localization.initial_pose",
                                            "KITTI 00 0-5 (LiDAR)");
}

TEST(LocalizeKitti, ReverseStereoFramesOnTheSavedMapFromAStartTwoMetresAndTenDegreesOff) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/sequences/06/image_0/000000.png");
  MapThenLocalizeInReverse<core::StereoFrame>("kitti06_stereo", Config("kitti_stereo.yaml"),
                                              "visual_frontend.localization.initial_pose",
                                              "KITTI 06 0-50 (stereo)");
}

TEST(LocalizeKitti, HeldOutStereoFramesOnAMapOfTheOthers) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/sequences/06/image_0/000000.png");
  const std::string config = Config("kitti_stereo.yaml");
  const auto frames = Read<core::StereoFrame>("kitti06_stereo", config);
  ASSERT_EQ(frames.size(), 51u);
  const auto truth = io::ReadKitti(test::SharedDataPath("kitti06_stereo/poses/06.txt")).poses;
  ASSERT_EQ(truth.size(), 51u);
  const std::string dir = ::testing::TempDir() + "/localize_heldout_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  api::System mapping(Options("kitti06_stereo", config, {}));
  for (std::size_t k = 0; k < frames.size(); k += 2) mapping.Push(frames[k]);
  mapping.Finish();
  mapping.SaveMap(dir + "/even.fsmap");
  const core::Trajectory mapped = mapping.Trajectory();
  ASSERT_EQ(mapped.size(), 26u);
  // KITTI's body is cam0: the ground truth's frame is frame 0's camera, which the mapping run
  // placed at mapped[0]; both runs' poses are compared there.
  const auto gt = [&](std::size_t k) {
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    M.topRows<3>() = truth[k];
    return core::SE3::FromMatrix(M);
  };
  const core::SE3 T_gt_map = gt(0) * mapped[0].T_world_body.Inverse();
  const auto error = [&](std::size_t k, const core::SE3& T) {
    return ((T_gt_map * T).translation - gt(k).translation).norm();
  };
  double mapped_worst = 0.0;
  for (std::size_t i = 0; i < mapped.size(); ++i)
    mapped_worst = std::max(mapped_worst, error(2 * i, mapped[i].T_world_body));

  api::System localizing(
      Options("kitti06_stereo", config,
              {"estimator.mode=localize", "estimator.map=" + dir + "/even.fsmap"}));
  for (std::size_t k = 1; k < frames.size(); k += 2) localizing.Push(frames[k]);
  localizing.Finish();
  const core::Trajectory localized = localizing.Trajectory();
  ASSERT_EQ(localized.size(), 25u);
  // Against the map: where the ground truth's motion from the previous (mapped) frame puts
  // the frame in the map, which is the map's own drift removed.
  double worst = 0.0, worst_to_map = 0.0, sum_to_map = 0.0;
  for (std::size_t i = 0; i < localized.size(); ++i) {
    const std::size_t k = 2 * i + 1;
    worst = std::max(worst, error(k, localized[i].T_world_body));
    const core::SE3 expected = mapped[i].T_world_body * (gt(k - 1).Inverse() * gt(k));
    const double e = (localized[i].T_world_body.translation - expected.translation).norm();
    worst_to_map = std::max(worst_to_map, e);
    sum_to_map += e;
  }
  std::printf(
      "KITTI 06 odd frames on the even frames' map: worst %.3f m from the ground truth "
      "(the map's own frames: worst %.3f m); against the map (its previous frame moved "
      "by the true motion): mean %.3f m, worst %.3f m\n",
      worst, mapped_worst, sum_to_map / 25.0, worst_to_map);
  EXPECT_LT(worst, mapped_worst + 0.05);  // no worse than the map itself
  EXPECT_LT(worst_to_map, 0.10);
  ASSERT_TRUE(localizing.Latest().localization.has_value());
  EXPECT_TRUE(localizing.Latest().localization->good);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fieldslam
