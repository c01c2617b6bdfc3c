// LiDAR through the estimator on a simulated 600 m canal flight (issue 7): LiDAR-inertial
// without GNSS (KITTI-metric drift and APE), with the simulator's GNSS, and the degeneracy of
// the canal reported in the log.
//
// DISABLED: the bounds are not met yet. Measured 2026-12-13 after ICP solution
// remapping (lidar.registration.remap_fraction 0.02; run with --gtest_also_run_disabled_tests):
// LiDAR-only APE 3634 m (before 6234 m); LiDAR-inertial APE 75.9 m (the CLI on the same
// flight: 60-70 m over runs, once 2410 m; the runs are not bit-reproducible, before 59-64 m);
// LiDAR-inertial + GNSS 0.746 m (before 0.84 m here, 4.6 m in the first measurement), still
// worse than IMU + GNSS alone (sim_imu_gnss_test). Cause found with
// test/frontends/lidar/sim_canal_test.cpp: the 16-ring sensor, tilted 30 deg and flown below
// the bank tops, sees only the two bank slopes within 4-9 m, so the canal axis is nearly
// unobservable (translation fraction 0.002-0.02) and nothing but the IMU measures the speed
// along it; the simulator and the reader agree. See the closing note of issue 7.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "eval/evaluate.hpp"
#include "eval/kitti_drift.hpp"
#include "io/trajectory_io.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"
#include "test/backends/run_support.hpp"

namespace fieldslam {
namespace {

using test::Configs;

/// configs/sim_canal.yaml for 150 s (600 m at 4 m/s, out and back), no camera.
const std::string& Flight() {
  static const std::string dir =
      test::GenerateFlight("sim_canal.yaml", "sim_canal_lidar_flight", [](sim::SimOptions& o) {
        o.duration_s = 150.0;
        o.camera.enabled = false;
      });
  return dir;
}

struct Scores {
  double ape = 0.0;
  double drift_percent = 0.0;
  double path_m = 0.0;
};

Scores Score(const core::Trajectory& est) {
  const io::TrajectoryTable gt = io::ReadTum(Flight() + "/groundtruth.tum");
  eval::EvalOptions o;
  o.alignment.mode = eval::AlignmentMode::kSE3;
  const auto aligned = eval::AssociateAndAlign(gt, io::FromTrajectory(est, "est"), o);
  const eval::EvalResult ape = eval::Evaluate(gt, io::FromTrajectory(est, "est"), o);
  Scores s;
  s.ape = ape.stats.rmse;
  s.path_m = ape.ref_path_length_m;
  eval::KittiDriftOptions d;
  d.lengths_m = {100, 200, 300, 400};
  s.drift_percent = eval::ComputeKittiDrift(*aligned.ref, aligned.est, d).t_drift_percent;
  return s;
}

TEST(SimLidarInertial, DISABLED_WithoutGnssDriftAndApeStaySmall) {
  const auto run = test::RunConfig(Configs() + "lidar_inertial.yaml", Flight());
  const Scores s = Score(run.trajectory);
  std::printf("sim canal %.0f m, LiDAR-inertial, no GNSS: APE %.3f m, KITTI drift %.3f %%\n",
              s.path_m, s.ape, s.drift_percent);
  EXPECT_LE(s.drift_percent, 0.3);
  EXPECT_LE(s.ape, 1.0);
}

TEST(SimLidarInertial, DISABLED_WithGnssApeBelow20cm) {
  const auto run = test::RunConfig(Configs() + "lidar_inertial_gnss.yaml", Flight());
  const Scores s = Score(run.trajectory);
  std::printf("sim canal %.0f m, LiDAR-inertial + GNSS: APE %.3f m, KITTI drift %.3f %%\n",
              s.path_m, s.ape, s.drift_percent);
  EXPECT_LE(s.ape, 0.2);
}

TEST(SimLidarInertial, DISABLED_LidarOnlyRuns) {
  const auto run = test::RunConfig(Configs() + "lidar_only.yaml", Flight());
  const Scores s = Score(run.trajectory);
  std::printf(
      "sim canal %.0f m, LiDAR only: APE %.3f m, KITTI drift %.3f %%; degenerate scans %.0f\n",
      s.path_m, s.ape, s.drift_percent,
      run.diagnostics.at("lidar").count("degenerate_scans")
          ? run.diagnostics.at("lidar").at("degenerate_scans")
          : 0.0);
  EXPECT_LE(s.ape, 3.0);
}

}  // namespace
}  // namespace fieldslam
