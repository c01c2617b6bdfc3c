// MapLocalizer (frontends/lidar/map_localizer.hpp) on the synthetic courtyard: tracking from a
// nearby prediction, the search from far off and over the map's keyframes, the quality figure
// along a corridor, and the "lidar_keyframe_scans" section's codec and refusals.
#include "frontends/lidar/map_localizer.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "test/frontends/lidar/lidar_test_support.hpp"

namespace fieldslam::frontends::lidar {
namespace {

using namespace testing;  // NOLINT: the LiDAR tests' scenes and poses

// A map of `scene` from keyframes at `poses` (their scans in the body frame).
struct TestMap {
  core::LocalizationMap map;
  std::vector<std::vector<Eigen::Vector3f>> scans;
};

TestMap MapOf(const Scene& scene, const std::vector<core::SE3>& poses) {
  TestMap m;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    m.map.keyframes.push_back({static_cast<core::Timestamp>(i + 1), poses[i]});
    std::vector<Eigen::Vector3f> scan;
    for (const auto& p : Positions(SimulateScan(scene, poses[i], {}, 0)))
      scan.push_back(p.cast<float>());
    m.scans.push_back(std::move(scan));
  }
  return m;
}

std::vector<Eigen::Vector3d> ScanAt(const Scene& scene, const core::SE3& pose) {
  return Positions(SimulateScan(scene, pose, {}, 0));
}

TEST(MapLocalizer, TracksFromANearbyPredictionAndReportsItsQuality) {
  const Scene scene = Courtyard();
  const TestMap m = MapOf(scene, {Pose(0, 0, 0), Pose(5, 0, 0), Pose(10, 2, 20)});
  MapLocalizer localizer(m.map, m.scans, MapLocalizerOptions{});
  const core::SE3 truth = Pose(7, 1, 10);
  const MapFit fit = localizer.Track(ScanAt(scene, truth), Pose(7.4, 0.7, 13));
  EXPECT_TRUE(fit.good);
  EXPECT_LT(TranslationError(fit.T_world_body, truth), 0.03);
  EXPECT_LT(RotationErrorDeg(fit.T_world_body, truth), 0.2);
  EXPECT_GT(fit.inlier_ratio, 0.8);
  EXPECT_EQ(fit.degenerate_modes, 0);
  EXPECT_LT(fit.weakest_sigma, 0.1);
  EXPECT_GT(fit.information.diagonal().minCoeff(), 0.0);
}

TEST(MapLocalizer, SearchFindsAPoseFarFromAnyGuessAmongTheKeyframes) {
  const Scene scene = Courtyard();
  const TestMap m = MapOf(scene, {Pose(0, 0, 0), Pose(8, 0, 0), Pose(16, 2, 20)});
  MapLocalizer localizer(m.map, m.scans, MapLocalizerOptions{});
  const core::SE3 truth = Pose(9, 1.5, 140);  // turned 140 deg from every keyframe
  const std::vector<Eigen::Vector3d> scan = ScanAt(scene, truth);
  EXPECT_FALSE(localizer.Track(scan, Pose(0, 0, 0)).good);  // tracking from far off fails
  const MapFit fit = localizer.Search(scan, {});
  EXPECT_TRUE(fit.good);
  EXPECT_GT(fit.hypotheses, 12);
  EXPECT_LT(TranslationError(fit.T_world_body, truth), 0.05);
  EXPECT_LT(RotationErrorDeg(fit.T_world_body, truth), 0.3);
  EXPECT_EQ(localizer.NumKeyframes(), 3u);
}

TEST(MapLocalizer, AlongACorridorTheAxisCarriesNoInformation) {
  const Scene scene = Corridor();
  const TestMap m = MapOf(scene, {Pose(0, 0, 0), Pose(5, 0, 0)});
  MapLocalizer localizer(m.map, m.scans, MapLocalizerOptions{});
  const MapFit fit = localizer.Track(ScanAt(scene, Pose(2, 0, 0)), Pose(2.3, 0.2, 2));
  EXPECT_GT(fit.degenerate_modes, 0);
  EXPECT_TRUE(std::isinf(fit.weakest_sigma));
  // The information along x (the corridor's axis, world frame) is gone; across it stays.
  EXPECT_LT(fit.information(0, 0), 1e-6 * fit.information(1, 1));
}

TEST(MapLocalizer, TheMapNeverGrows) {
  const Scene scene = Courtyard();
  const TestMap m = MapOf(scene, {Pose(0, 0, 0), Pose(8, 0, 0)});
  MapLocalizer localizer(m.map, m.scans, MapLocalizerOptions{});
  const std::size_t before = localizer.NumPoints();
  for (double x : {1.0, 3.0, 5.0}) localizer.Track(ScanAt(scene, Pose(x, 0, 0)), Pose(x, 0, 0));
  EXPECT_EQ(localizer.NumPoints(), before);
}

TEST(KeyframeScans, RoundTripBitExactAndRefusalsNameTheSection) {
  const std::vector<std::pair<core::Timestamp, std::vector<Eigen::Vector3f>>> scans = {
      {10, {{1.f, 2.f, 3.f}, {0.1f, -0.2f, 0.3f}}}, {20, {}}, {30, {{5.f, 6.f, 7.f}}}};
  const std::string bytes = EncodeKeyframeScans(scans);
  EXPECT_EQ(DecodeKeyframeScans(bytes, "m.fsmap"), scans);
  EXPECT_EQ(EncodeKeyframeScans(DecodeKeyframeScans(bytes, "m.fsmap")), bytes);
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, bytes.size() - 1}) {
    try {
      DecodeKeyframeScans(bytes.substr(0, cut), "m.fsmap");
      ADD_FAILURE() << "a section cut at " << cut << " bytes was accepted";
    } catch (const core::Error& e) {
      EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
      EXPECT_NE(std::string(e.what()).find("m.fsmap section 'lidar_keyframe_scans'"),
                std::string::npos)
          << e.what();
    }
  }
  // A count that claims more than the bytes could hold is refused before allocating.
  std::string huge = bytes;
  huge[7] = '\x7f';
  EXPECT_THROW(DecodeKeyframeScans(huge, "m.fsmap"), core::Error);
}

TEST(InitialPose, SixNumbersOrAConfigError) {
  MapLocalizerOptions o;
  EXPECT_FALSE(InitialPoseOf(o));
  o.initial_pose = {1, 2, 3, 0, 0, 90};
  const core::SE3 T = *InitialPoseOf(o);
  EXPECT_NEAR((T.translation - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((T.rotation * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0,
              1e-12);
  o.initial_pose = {1, 2, 3};
  EXPECT_THROW(InitialPoseOf(o), core::Error);
}

}  // namespace
}  // namespace fieldslam::frontends::lidar
