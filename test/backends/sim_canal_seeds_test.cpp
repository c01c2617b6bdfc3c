// LiDAR-inertial odometry without GNSS (configs/lidar_inertial_canal.yaml) over several simulated
// flights of the small canal (configs/sim_canal_small.yaml: 60 s, 215 m out and back, 4 m wide,
// banks 1.8 m, a UAV 2 m over the water), scored as `fieldslam run` scores them (every written
// frame, SE(3)-aligned APE and KITTI drift). A bound on the mean and the worst over seeds, not on
// one flight: the canal's axis rests on the IMU wherever nothing in view constrains it, and one
// flight says little about the next.
//
// The seeds: 1-8 were used to choose the settings (docs/LIDAR_CANAL.md), 9-16 were only measured;
// this test flies 17-20, which were never flown while the settings were chosen (four 60 s flights
// fit its time budget). The 16-seed figures of both canal configs and their command
// (bench/backends/canal_seeds.sh): bench/BENCHMARK.md.
// FIELDSLAM_SIM_LIDAR_OVERRIDES="key=value;..." measures variants.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "sim/sim_options.hpp"
#include "test/backends/run_support.hpp"

namespace fieldslam {
namespace {

using test::Configs;

/// Held-out seeds (never flown while the settings were chosen).
constexpr int kSeeds[] = {17, 18, 19, 20};

/// configs/sim_canal_small.yaml with `seed`, no camera.
std::string Flight(int seed) {
  return test::GenerateFlight("sim_canal_small.yaml", "sim_canal_small_seed" + std::to_string(seed),
                              [seed](sim::SimOptions& o) {
                                o.seed = seed;
                                o.camera.enabled = false;
                              });
}

/// Extra `key=value` overrides from FIELDSLAM_SIM_LIDAR_OVERRIDES (';'-separated); none by default.
std::vector<core::ConfigOverride> Overrides() {
  std::vector<core::ConfigOverride> out;
  const char* env = std::getenv("FIELDSLAM_SIM_LIDAR_OVERRIDES");
  std::istringstream list(env != nullptr ? env : "");
  std::string item;
  while (std::getline(list, item, ';'))
    if (!item.empty()) out.push_back(core::ParseOverride(item));
  return out;
}

// Only generates this file's flights into the flight cache: ctest runs it first (the
// <executable>_flights fixture, test/CMakeLists.txt), then the tests reading them.
TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  for (const int seed : kSeeds)
    EXPECT_TRUE(std::filesystem::exists(Flight(seed) + "/groundtruth.tum")) << seed;
}

// Mean KITTI drift within 0.5 % and no flight above 1.5 % (issue 30), with the written
// trajectory of every frame as `fieldslam run` writes and scores it. About 45 s CPU (four 60 s
// flights).
TEST(SimCanalSeeds, WithoutGnssMeanDriftWithinHalfPercentAndNoSeedAbove1p5) {
  double sum = 0.0, worst = 0.0;
  for (const int seed : kSeeds) {
    const std::string dataset = Flight(seed);
    const auto run = test::RunConfig(Configs() + "lidar_inertial_canal.yaml", dataset, Overrides());
    const test::TrajectoryScore s = test::ScoreAgainstGroundTruth(
        dataset, run.trajectory, {100, 200, 300, 400, 500, 600, 700, 800});
    std::printf(
        "sim canal small, seed %d, LiDAR-inertial, no GNSS: APE %.3f m, KITTI drift %.3f %%"
        " over %.0f m\n",
        seed, s.ape.stats.rmse, s.drift_percent, s.ape.ref_path_length_m);
    EXPECT_LE(s.drift_percent, 1.5) << "seed " << seed;
    sum += s.drift_percent;
    worst = std::max(worst, s.drift_percent);
  }
  const double mean = sum / static_cast<double>(std::size(kSeeds));
  std::printf("sim canal small, seeds 17-20: mean drift %.3f %%, worst %.3f %%\n", mean, worst);
  EXPECT_LE(mean, 0.5);
}

}  // namespace
}  // namespace fieldslam
