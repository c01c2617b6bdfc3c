// The visual frontend on real stereo: KITTI 06 frames 0-50 against the benchmark's ground truth
// (APE, per-frame RPE), the EuRoC V1_01 excerpt where the drone stands still (drift).
#include <gtest/gtest.h>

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
    std::printf("frame %2lld %-11s feat %4d stereo %4d map %4d tracked %4d inl %4d (%.2f) "
                "par %5.1f px kf %d  %.1f ms\n",
                static_cast<long long>(r.frame_index), ToString(r.status),
                r.diagnostics.features_left, r.diagnostics.stereo_matches,
                r.diagnostics.map_landmarks, r.diagnostics.tracked_landmarks,
                r.diagnostics.inliers, r.diagnostics.inlier_ratio, r.diagnostics.parallax_px,
                r.is_keyframe ? 1 : 0, r.diagnostics.total_ms);
  }
  const auto score = test::Score(gt.poses, test::Poses(results));
  std::printf("KITTI 06 frames 0-50 (%.1f m): APE %.3f m RMSE, RPE median %.2f cm (max %.2f cm), "
              "rotation median %.3f deg, %d of %zu frames tracked, %.1f ms/frame\n",
              score.path_length_m, score.ape_rmse_m, 100.0 * score.rpe_median_m,
              100.0 * score.rpe_max_m, score.rpe_rot_median_deg, ok, results.size(),
              total_ms / static_cast<double>(results.size()));
  EXPECT_EQ(results.front().status, TrackingStatus::kInitialized);
  EXPECT_EQ(ok, 50);
  EXPECT_LE(score.ape_rmse_m, 0.3);
  EXPECT_LE(score.rpe_median_m, 0.02);
}

}  // namespace
}  // namespace fieldslam::frontends::visual
