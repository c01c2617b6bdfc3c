// KITTI odometry drift: synthetic cases with known answers, and kitti-odom-eval's example
// results against numbers derived independently (a pure-Python re-implementation of the
// devkit's evaluate_odometry.cpp definition, run once; the values are pinned here).
#include "eval/kitti_drift.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "test/support/data.hpp"

namespace fieldslam::eval {
namespace {

std::vector<io::Pose34> StraightLine(std::size_t n, double step_m, double scale = 1.0) {
  std::vector<io::Pose34> poses(n, io::Pose34::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    poses[i].leftCols<3>().setIdentity();
    poses[i](2, 3) = scale * step_m * static_cast<double>(i);  // KITTI: forward is z
  }
  return poses;
}

TEST(KittiDrift, PerfectResultHasZeroDrift) {
  const auto gt = StraightLine(2000, 1.0);
  const KittiDrift d = ComputeKittiDrift(gt, gt);
  EXPECT_NEAR(d.t_drift_percent, 0.0, 1e-9);
  EXPECT_NEAR(d.r_drift_deg_per_100m, 0.0, 1e-9);
  ASSERT_EQ(d.per_length.size(), 8u);
  // Starts every 10 frames; a segment of L m ends at the first frame beyond L m.
  EXPECT_EQ(d.per_length[0].segments, (2000 - 101 + 9) / 10);
  EXPECT_EQ(d.segment_errors.front().last_frame, 101u);
}

TEST(KittiDrift, ScaleErrorIsTranslationalDrift) {
  const auto gt = StraightLine(1500, 1.0);
  const auto res = StraightLine(1500, 1.0, 1.01);
  const KittiDrift d = ComputeKittiDrift(gt, res);
  // Each segment spans (last - first) m of ground truth, 1.01 times that in the result.
  for (const auto& s : d.segment_errors) {
    EXPECT_NEAR(s.t_err * s.length_m, 0.01 * static_cast<double>(s.last_frame - s.first_frame),
                1e-9);
  }
  EXPECT_NEAR(d.t_drift_percent, 1.0, 0.02);  // ~1 %, segments overshoot L by < 1 m
  EXPECT_NEAR(d.r_drift_deg_per_100m, 0.0, 1e-9);
}

TEST(KittiDrift, TooShortIsAClearError) {
  const auto gt = StraightLine(50, 1.0);
  EXPECT_THROW(ComputeKittiDrift(gt, gt), core::Error);
  EXPECT_THROW(ComputeKittiDrift(gt, StraightLine(49, 1.0)), core::Error);
}

struct Expected {
  const char* example;
  const char* seq;
  double t_percent;
  double r_deg_per_100m;
  std::size_t segments;
};

TEST(KittiDrift, MatchesDevkitDefinitionOnExampleResults) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti_gt/example_results/example_1/09.txt");
  // example_0 skips frames (13-column files with frame index, from frame 2) and is an unscaled
  // result, hence its large translational drift; example_1 is complete.
  const Expected cases[] = {
      {"example_0", "09", 72.109181857267, 0.249056186746, 950},
      {"example_0", "10", 82.069971336662, 0.304589951945, 456},
      {"example_1", "09", 2.606842940387, 0.287707221987, 958},
      {"example_1", "10", 2.293174110928, 0.369334674006, 464},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.example) + "/" + c.seq);
    const auto gt =
        io::ReadKitti(test::SharedDataPath(std::string("kitti_gt/poses/") + c.seq + ".txt"));
    const auto res = io::ReadKitti(test::SharedDataPath(std::string("kitti_gt/example_results/") +
                                                        c.example + "/" + c.seq + ".txt"));
    const KittiDrift d = ComputeKittiDrift(gt, res);
    EXPECT_EQ(d.segments, c.segments);
    EXPECT_NEAR(d.t_drift_percent, c.t_percent, 1e-9 * c.t_percent);
    EXPECT_NEAR(d.r_drift_deg_per_100m, c.r_deg_per_100m, 1e-9 * c.r_deg_per_100m);
    std::printf("[kitti] %s/%s: t %.4f %%, r %.4f deg/100m over %zu segments\n", c.example, c.seq,
                d.t_drift_percent, d.r_drift_deg_per_100m, d.segments);
  }
}

}  // namespace
}  // namespace fieldslam::eval
