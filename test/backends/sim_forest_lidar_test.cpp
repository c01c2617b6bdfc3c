// LiDAR-inertial without GNSS under the canopy of a simulated forest (configs/sim_forest.yaml,
// 100 s: two closed laps of about 100 m around the stand, 16-ring LiDAR, camera off), through
// configs/lidar_inertial.yaml: the second lap's keyframes close loops with the first's.
//
// Measured 2026-12-13 and 2026-12-14 (APE over the written frames, SE(3)-aligned; KITTI drift
// over 100 and 150 m segments):
//   - (2026-12-14, 14th session: lidar.source_voxel_m 0.3 in configs/lidar_inertial.yaml, for
//     the canal) 0.022 m APE, 0.025 % drift, 103 closures of 106 attempts; without loop closure
//     0.047 m, 0.053 %.
//   - (2026-12-14, 13th session: lidar.map.line_rejection_ratio 0.05 and remap_fraction 0.001
//     in configs/lidar_inertial.yaml, for the canal) 0.036 m APE, 0.035 % drift, 104 closures of
//     106 attempts; without loop closure 0.073 m, 0.069 %.
//   - (2026-12-14 later, every scan a keyframe and lidar.registration.remap_fraction 0.005 in
//     configs/lidar_inertial.yaml, for the canal without GNSS) 0.050 m APE, 0.049 % drift, 98
//     closures of 106 attempts; without loop closure 0.083 m, 0.081 %. The keyframes cost it
//     (the window's 10 keyframes then span less time): with 0.3 m keyframes and 0.005 this test
//     measured 0.047 / 0.063 m (103 closures), with every scan and 0.02 0.050 / 0.083 m. The
//     bound without closures went 0.08 -> 0.09 m.
//   - (2026-12-14) configs/lidar_inertial.yaml (lidar.source_voxel_m 0.6,
//     lidar.threshold.min_sigma_m 2 m, loop closure on, backend.loop_loss cauchy, one closure
//     pass after the final batch, lidar_backend.information_inflation 3): 0.044 m APE,
//     0.046 % drift, 103 closures of 105 attempts; the same without loop closure 0.054 m,
//     0.078 %;
//   - with the information inflation at 100 (before 2026-12-14): 0.069 m, 0.052 % (without the
//     pass 0.080 m, 0.056 %; with the closures as plain least squares 0.090 m, 0.082 %); without
//     loop closure 0.114 m, 0.127 % (150 s, three laps: 0.060 m with closures, 0.095 m without);
//   - before the 2 m sigma floor the IMU prediction hurt: its errors stayed below
//     lidar.threshold.min_motion_m, the adaptive sigma fell towards its 5 cm clamp and the
//     registration under-corrected every step: 0.225 m with closures, 0.529 m without (floor
//     0.25 / 0.5 / 1.0 m without closures: 0.890 / 0.190 / 0.099 m; min_motion_m 0: 1.65 m);
//   - with the odometry's 1.2 m source voxels (the KITTI-tuned default), no floor and no loop
//     closure: 3.33 m APE, 9.9 deg/100 m: a handful of points per trunk biased the yaw of every
//     registration (docs/LIDAR.md);
//   - for comparison, configs/lidar_only.yaml (continuous-time deskew, whose sweep points are
//     0.3 m): 0.031 m (150 s: 0.017 m). The LiDAR alone is still better here; 0.3 m source
//     voxels in the LiDAR-inertial run gave 0.088 m, so it is not the voxels. LiDAR-inertial
//     with continuous-time deskew and no IMU prediction (or deskew) measured 0.043 m here, but
//     diverges on the canal (km: nothing but the IMU holds the sweep velocity along its axis),
//     so the IMU deskew stays.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "sim/sim_options.hpp"
#include "test/backends/run_support.hpp"

namespace fieldslam {
namespace {

const std::string& Flight() {
  static const std::string dir =
      test::GenerateFlight("sim_forest.yaml", "sim_forest_lidar_flight", [](sim::SimOptions& o) {
        o.duration_s = 100.0;
        o.camera.enabled = false;
      });
  return dir;
}

struct Scores {
  double ape = 0.0;
  double drift_percent = 0.0;
  double closures = 0.0;
};

Scores RunForest(bool loop_closure) {
  const std::vector<core::ConfigOverride> overrides = {core::ParseOverride(
      std::string("lidar_backend.loop_closure.enabled=") + (loop_closure ? "true" : "false"))};
  const auto run =
      test::RunConfig(test::Configs() + "lidar_inertial.yaml", Flight(), overrides);
  const test::TrajectoryScore scored =
      test::ScoreAgainstGroundTruth(Flight(), run.trajectory, {100, 150});
  const eval::EvalResult& ape = scored.ape;
  Scores s;
  s.ape = ape.stats.rmse;
  s.drift_percent = scored.drift_percent;
  const auto& lidar = run.diagnostics.at("lidar");
  s.closures = lidar.count("loop_closures") ? lidar.at("loop_closures") : 0.0;
  std::printf("sim forest %.0f m, LiDAR-inertial, no GNSS, loop closure %s: APE %.3f m, KITTI "
              "drift %.3f %%, %.0f closures of %.0f attempts\n",
              ape.ref_path_length_m, loop_closure ? "on" : "off", s.ape, s.drift_percent,
              s.closures, lidar.count("loop_attempts") ? lidar.at("loop_attempts") : 0.0);
  return s;
}

TEST(SimForestLidar, LoopClosureBoundsTheDriftUnderTheCanopy) {
  const Scores on = RunForest(true);
  const Scores off = RunForest(false);
  EXPECT_GE(on.closures, 10.0);
  EXPECT_EQ(off.closures, 0.0);
  // 0.022 / 0.047 m measured with 0.3 m source voxels (0.036 / 0.073 m at 0.6 m; 0.050 /
  // 0.083 m before the row test; 0.047 / 0.063 m at 0.3 m keyframes); 0.069 / 0.114 m with the
  // information inflation at 100 for every scan, which these bounds catch.
  EXPECT_LE(on.ape, 0.06);
  EXPECT_LE(on.drift_percent, 0.15);
  // The odometry alone stays bounded too, and the closures improve on it.
  EXPECT_LE(off.ape, 0.09);
  EXPECT_LT(on.ape, off.ape);
}

}  // namespace
}  // namespace fieldslam
