// LiDAR-inertial without GNSS under the canopy of a simulated forest (configs/sim_forest.yaml,
// 100 s: two closed laps of about 100 m around the stand, 16-ring LiDAR, camera off), through
// configs/lidar_inertial.yaml: the second lap's keyframes close loops with the first's.
// Runs the flight with and without loop closure and prints APE (written frames, SE(3)-aligned),
// KITTI drift and the closures; the figures: docs/LIDAR.md, their history: docs/experiments.md.
// Closures by place recognition alone (the proximity search off) are tested on the 580 m lap
// (sim_forest_lap_test.cpp), where the drift outgrows any proximity search.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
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

// Only generates this file's flights into the flight cache: ctest runs it first (the
// <executable>_flights fixture, test/CMakeLists.txt), then the tests reading them.
TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  EXPECT_TRUE(std::filesystem::exists(Flight() + "/groundtruth.tum"));
}

struct Scores {
  double ape = 0.0;
  double drift_percent = 0.0;
  double closures = 0.0;
};

Scores RunForest(bool loop_closure) {
  const std::vector<core::ConfigOverride> overrides = {core::ParseOverride(
      std::string("lidar_frontend.loop_closure.enabled=") + (loop_closure ? "true" : "false"))};
  const auto run = test::RunConfig(test::Configs() + "lidar_inertial.yaml", Flight(), overrides);
  const test::TrajectoryScore scored =
      test::ScoreAgainstGroundTruth(Flight(), run.trajectory, {100, 150});
  const eval::EvalResult& ape = scored.ape;
  Scores s;
  s.ape = ape.stats.rmse;
  s.drift_percent = scored.drift_percent;
  const auto& lidar = run.diagnostics.at("lidar");
  s.closures = lidar.count("loop_closures") ? lidar.at("loop_closures") : 0.0;
  std::printf(
      "sim forest %.0f m, LiDAR-inertial, no GNSS, loop closure %s: APE %.3f m, KITTI "
      "drift %.3f %%, %.0f closures of %.0f attempts\n",
      ape.ref_path_length_m, loop_closure ? "on" : "off", s.ape, s.drift_percent, s.closures,
      lidar.count("loop_attempts") ? lidar.at("loop_attempts") : 0.0);
  return s;
}

TEST(SimForestLidar, LoopClosureBoundsTheDriftUnderTheCanopy) {
  const Scores on = RunForest(true);
  const Scores off = RunForest(false);
  EXPECT_GE(on.closures, 10.0);
  EXPECT_EQ(off.closures, 0.0);
  // The bounds sit about 2x above the figures the test prints, and below what the registration
  // information inflated at 100 on every scan gives, which they are meant to catch.
  EXPECT_LE(on.ape, 0.06);
  EXPECT_LE(on.drift_percent, 0.15);
  // The odometry alone stays bounded too, and the closures improve on it.
  EXPECT_LE(off.ape, 0.09);
  EXPECT_LT(on.ape, off.ape);
}

}  // namespace
}  // namespace fieldslam
