// A lap of more than 500 m under the canopy of a simulated 240 m forest stand (configs/
// sim_forest.yaml, one lap back to the start, then 40 m on along it, 4 m/s, no GNSS), with the
// proximity loop search off (search_radius_m 0), so only place recognition can close the loop:
// by Scan Context on the LiDAR (configs/lidar_inertial.yaml) and by the bag of words with stereo
// PnP on the camera (configs/sim_stereo_imu.yaml; the camera at 376x240 and 4 Hz, which keeps
// the rendering affordable). The closures pass the loop guard, the online global graph revises
// the lap on the PoseBus before the stream ends, and the online estimate at the end is bounded.
// Printed: APE of the window's own estimates (what each keyframe was when it left the window,
// without the global graph), after the online revisions, and of the final batch. Figures:
// docs/BACKEND.md.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "sim/sim_options.hpp"
#include "test/backends/run_support.hpp"

namespace fieldslam {
namespace {

const std::string& LapFlight(int seed) {
  static std::map<int, std::string> dirs;
  auto it = dirs.find(seed);
  if (it != dirs.end()) return it->second;
  const std::string name = "sim_forest_lap_flight_seed" + std::to_string(seed);
  return dirs[seed] = test::GenerateFlight("sim_forest.yaml", name, [seed](sim::SimOptions& o) {
           o.seed = seed;
           o.duration_s = 145.0;
           o.forest.size_x_m = 240.0;
           o.forest.size_y_m = 240.0;
           o.trajectory.speed_mps = 4.0;
           o.trajectory.overrun_m = 40.0;
           o.camera.rate_hz = 4.0;
           o.camera.width = 376;
           o.camera.height = 240;
           o.camera.fx = o.camera.fy = 230.0;
           o.camera.cx = 188.0;
           o.camera.cy = 120.0;
           o.camera.write_labels = false;
         });
}

// Seed 1 is the forest's shipped seed; 7 was never run before the bounds below were set.
constexpr int kSeeds[] = {1, 7};

// Only generates this file's flights into the flight cache: ctest runs it first (the
// <executable>_flights fixture, test/CMakeLists.txt), then the tests reading them.
TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  for (int seed : kSeeds)
    EXPECT_TRUE(std::filesystem::exists(LapFlight(seed) + "/groundtruth.tum"));
}

struct LapBounds {
  double closures;      // place-recognition closures at least
  double online_ape_m;  // after the online revisions, at most
  double final_ape_m;   // final batch, at most
};

double Value(const std::map<std::string, double>& m, const char* key) {
  return m.count(key) ? m.at(key) : 0.0;
}

void CheckLap(const std::string& config, const std::string& frontend,
              const std::vector<std::string>& overrides_text, const LapBounds& bounds) {
  for (int seed : kSeeds) {
    const std::string& flight = LapFlight(seed);
    std::vector<core::ConfigOverride> overrides;
    for (const auto& o : overrides_text) overrides.push_back(core::ParseOverride(o));
    test::OnlinePoses online;
    const auto run =
        test::RunConfig(test::Configs() + config, flight, overrides, {}, online.Hook());
    const auto ape = [&flight](const core::Trajectory& t) {
      return test::ScoreAgainstGroundTruth(flight, t, {100}).ape;
    };
    const eval::EvalResult before = ape(online.window_estimates);
    const double after = ape(online.Trajectory()).stats.rmse;
    const double final_ape = ape(run.trajectory).stats.rmse;
    const auto& front = run.diagnostics.at(frontend);
    const auto& backend = run.diagnostics.at("backend");
    std::printf(
        "sim forest lap, %s, seed %d, %.0f m, place recognition only: %.0f closures of %.0f "
        "candidates, %.0f online solves, %d past keyframes revised before the end; APE of the "
        "window's own estimates %.3f m, after the online revisions %.3f m, final %.3f m\n",
        frontend.c_str(), seed, before.ref_path_length_m, Value(front, "loop_place_closures"),
        Value(front, "loop_place_candidates"), Value(backend, "global_solves_applied"),
        online.RevisedAfterLeavingTheWindow(), before.stats.rmse, after, final_ape);
    EXPECT_GE(before.ref_path_length_m, 500.0) << seed;
    EXPECT_GE(Value(front, "loop_place_closures"), bounds.closures) << seed;
    EXPECT_GE(Value(backend, "global_solves_applied"), 1.0) << seed;
    // Most of the lap left the window before the loop and was revised online.
    EXPECT_GE(online.RevisedAfterLeavingTheWindow(), static_cast<int>(online.poses.size() / 2))
        << seed;
    EXPECT_LE(after, bounds.online_ape_m) << seed;
    EXPECT_LE(final_ape, bounds.final_ape_m) << seed;
  }
}

TEST(SimForestLap, LidarPlaceRecognitionClosesTheLapAndRevisesItOnline) {
  CheckLap(
      "lidar_inertial.yaml", "lidar",
      {"lidar_frontend.loop_closure.enabled=true", "lidar_frontend.loop_closure.search_radius_m=0"},
      {5.0, 0.15, 0.10});
}

TEST(SimForestLap, VisualPlaceRecognitionClosesTheLapAndRevisesItOnline) {
  CheckLap("sim_stereo_imu.yaml", "visual", {"visual_frontend.loop_closure.enabled=true"},
           {5.0, 1.0, 0.8});
}

}  // namespace
}  // namespace fieldslam
