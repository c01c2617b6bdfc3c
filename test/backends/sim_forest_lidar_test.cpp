// LiDAR-inertial without GNSS under the canopy of a simulated forest (configs/sim_forest.yaml,
// 100 s: two closed laps of about 100 m around the stand, 16-ring LiDAR, camera off), through
// configs/lidar_inertial.yaml: the second lap's keyframes close loops with the first's.
// Runs the flight with and without loop closure and prints APE (written frames, SE(3)-aligned),
// KITTI drift and the closures; the figures: docs/LIDAR.md, their history: docs/experiments.md.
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

// The drift outgrows the proximity search (search_radius_m 0: none at all): the second lap's
// keyframes find the first lap's by their Scan Context, the closures pass the consistency guard,
// and the online global graph revises the first lap on the PoseBus before the stream ends.
TEST(SimForestLidar, PlaceRecognitionClosesTheLoopAndRevisesThePastOnline) {
  test::OnlinePoses online;
  const test::EstimatorHook hook = online.Hook();
  const std::vector<core::ConfigOverride> overrides = {
      core::ParseOverride("lidar_frontend.loop_closure.enabled=true"),
      core::ParseOverride("lidar_frontend.loop_closure.search_radius_m=0")};
  const auto run =
      test::RunConfig(test::Configs() + "lidar_inertial.yaml", Flight(), overrides, {}, hook);
  const core::Trajectory online_keyframes = online.Trajectory();
  const int revised = online.RevisedAfterLeavingTheWindow();
  const double online_ape =
      test::ScoreAgainstGroundTruth(Flight(), online_keyframes, {100}).ape.stats.rmse;
  const double final_ape =
      test::ScoreAgainstGroundTruth(Flight(), run.trajectory, {100}).ape.stats.rmse;
  const auto& lidar = run.diagnostics.at("lidar");
  const auto& backend = run.diagnostics.at("backend");
  const auto value = [](const std::map<std::string, double>& m, const char* k) {
    return m.count(k) ? m.at(k) : 0.0;
  };
  std::printf(
      "sim forest, place recognition only: %.0f candidates, %.0f closures through the guard, "
      "%.0f online global solves, %d past keyframes revised before the end; APE online %.3f m, "
      "final %.3f m\n",
      value(lidar, "loop_place_candidates"), value(lidar, "loop_place_closures"),
      value(backend, "global_solves_applied"), revised, online_ape, final_ape);
  EXPECT_GE(value(lidar, "loop_place_closures"), 5.0);
  EXPECT_GE(value(backend, "global_solves_applied"), 1.0);
  EXPECT_GE(revised, 20);
  EXPECT_LE(online_ape, 0.15);
  EXPECT_LE(final_ape, 0.06);
}

}  // namespace
}  // namespace fieldslam
