// The visual frontend on real stereo: KITTI 06 frames 0-50 against the benchmark's ground truth
// (APE, per-frame RPE), the EuRoC V1_01 excerpt where the drone stands still (drift).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "io/trajectory_io.hpp"
#include "test/frontends/visual/visual_test_support.hpp"
#include "test/support/data.hpp"

namespace fieldslam::frontends::visual {
namespace {

TEST(RealData, Kitti06StereoOdometryMeetsApeAndRpe) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/sequences/06");
  const auto sequence = test::LoadKitti(fieldslam::test::SharedDataPath("kitti06_stereo"), "06");
  ASSERT_EQ(sequence.frames.size(), 51u);
  const auto results = test::Run(sequence);
  const auto gt = io::ReadKitti(fieldslam::test::SharedDataPath("kitti06_stereo/poses/06.txt"));
  ASSERT_EQ(gt.poses.size(), results.size());
  int ok = 0;
  double total_ms = 0.0;
  for (const auto& r : results) {
    ok += r.status == TrackingStatus::kOk ? 1 : 0;
    total_ms += r.diagnostics.total_ms;
    std::printf(
        "frame %2lld %-11s feat %4d stereo %4d map %4d tracked %4d inl %4d (%.2f) "
        "par %5.1f px kf %d  %.1f ms\n",
        static_cast<long long>(r.frame_index), ToString(r.status), r.diagnostics.features_left,
        r.diagnostics.stereo_matches, r.diagnostics.map_landmarks, r.diagnostics.tracked_landmarks,
        r.diagnostics.inliers, r.diagnostics.inlier_ratio, r.diagnostics.parallax_px,
        r.is_keyframe ? 1 : 0, r.diagnostics.total_ms);
  }
  const auto estimate = test::Poses(results);
  const auto score = test::Score(gt.poses, estimate);
  double length = 0.0;
  for (std::size_t i = 1; i < estimate.size(); ++i) {
    length += (estimate[i].col(3) - estimate[i - 1].col(3)).norm();
  }
  std::printf(
      "KITTI 06 frames 0-50 (%.1f m): APE %.3f m RMSE, RPE median %.2f cm (max %.2f cm), "
      "rotation median %.3f deg, path length ratio %.4f, %d of %zu frames tracked, %.1f "
      "ms/frame\n",
      score.path_length_m, score.ape_rmse_m, 100.0 * score.rpe_median_m, 100.0 * score.rpe_max_m,
      score.rpe_rot_median_deg, length / score.path_length_m, ok, results.size(),
      total_ms / static_cast<double>(results.size()));
  EXPECT_EQ(results.front().status, TrackingStatus::kInitialized);
  EXPECT_EQ(ok, 50);
  EXPECT_LE(score.ape_rmse_m, 0.3);
  EXPECT_LE(score.rpe_median_m, 0.02);
}

}  // namespace
}  // namespace fieldslam::frontends::visual

namespace fieldslam::frontends::visual {
namespace {

TEST(RealData, EurocStaticStereoStaysNearTheStart) {
  FIELDSLAM_REQUIRE_SHARED_DATA("euroc_v101_excerpt/mav0");
  const auto sequence = test::LoadEuroc(fieldslam::test::SharedDataPath("euroc_v101_excerpt"));
  ASSERT_EQ(sequence.frames.size(), 40u);
  const auto results = test::Run(sequence);
  double max_drift = 0.0, max_angle = 0.0;
  int ok = 0;
  for (const auto& r : results) {
    ok += r.status == TrackingStatus::kOk ? 1 : 0;
    max_drift = std::max(max_drift, r.T_world_camera.translation.norm());
    max_angle = std::max(max_angle, core::AngleOf(r.T_world_camera.rotation) * 180.0 / M_PI);
    std::printf(
        "frame %2lld %-11s feat %4d stereo %4d map %4d tracked %4d inl %4d (%.2f) "
        "drift %.1f mm kf %d %s\n",
        static_cast<long long>(r.frame_index), ToString(r.status), r.diagnostics.features_left,
        r.diagnostics.stereo_matches, r.diagnostics.map_landmarks, r.diagnostics.tracked_landmarks,
        r.diagnostics.inliers, r.diagnostics.inlier_ratio,
        1e3 * r.T_world_camera.translation.norm(), r.is_keyframe ? 1 : 0, r.note.c_str());
  }
  // How still the drone is, from the ground truth over the excerpt (TUM, Vicon body frame).
  const auto gt =
      io::ReadTum(fieldslam::test::SharedDataPath("euroc_v101_excerpt/groundtruth_tum.txt"));
  double gt_motion = 0.0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    gt_motion = std::max(gt_motion, (gt.position(i) - gt.position(0)).norm());
  }
  std::printf("ground truth: %zu poses, largest displacement from the first %.1f mm\n", gt.size(),
              1e3 * gt_motion);
  const double final_drift = results.back().T_world_camera.translation.norm();
  std::printf(
      "EuRoC V1_01 excerpt (40 frames, 2 s, still): final drift %.1f mm, max %.1f mm, "
      "max rotation %.3f deg, %d of %zu frames tracked\n",
      1e3 * final_drift, 1e3 * max_drift, max_angle, ok, results.size());
  EXPECT_EQ(ok, 39);
  EXPECT_LE(max_drift, 0.02);  // Ground truth moves < 3 mm; stereo noise, not motion, is left.
  EXPECT_LE(max_angle, 0.5);
}

}  // namespace
}  // namespace fieldslam::frontends::visual
