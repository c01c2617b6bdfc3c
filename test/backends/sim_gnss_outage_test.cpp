// The demo's experiment (apps/demo_config.hpp: the canal flight, LiDAR-inertial + GNSS) with
// the GNSS faults of tracker issue 32: a 30 s outage well after the alignment, and a first fix
// 1 km off. The GNSS frontend must re-acquire after the outage (the prediction drifted, the
// fixes did not) and must not take the bad first fix as the ENU origin.
// One flight per seed, generated once per test run (test/support/flight_cache.hpp): the demo's
// 155 s flight, the outage at 60-90 s (around the canal end's turn), as the tracker ran it
// (FIELDSLAM_GNSS_OUTAGE_DURATION_S and _START_S move them).
// FIELDSLAM_GNSS_OUTAGE_OVERRIDES="key=value;..." measures variants of the config;
// FIELDSLAM_GNSS_OUTAGE_LOG=1 prints the runs' GNSS log lines.
// Seed 1 was used while tuning the gate; seed 2 was not.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "apps/demo_config.hpp"
#include "core/geodesy.hpp"
#include "test/backends/run_support.hpp"
#include "test/support/data.hpp"

namespace fieldslam {
namespace {

constexpr double kOutageLengthS = 30.0;

double FromEnv(const char* name, double fallback) {
  const char* env = std::getenv(name);
  return env != nullptr ? std::atof(env) : fallback;
}
double FlightDuration() { return FromEnv("FIELDSLAM_GNSS_OUTAGE_DURATION_S", 155.0); }
/// The outage covers the canal end's turn (the flight's middle).
double OutageStart() { return FromEnv("FIELDSLAM_GNSS_OUTAGE_START_S", 60.0); }

/// The demo's experiment as a config file.
const std::string& DemoConfig() {
  static const std::string path = [] {
    const std::string p = test::MakeTempDir("gnss_outage_demo") + "/demo.yaml";
    std::ofstream(p) << apps::kDemoConfigYaml;
    return p;
  }();
  return path;
}

std::vector<core::ConfigOverride> Overrides() {
  std::vector<core::ConfigOverride> out;
  const char* env = std::getenv("FIELDSLAM_GNSS_OUTAGE_OVERRIDES");
  if (env == nullptr) return out;
  std::string all(env);
  std::size_t start = 0;
  while (start < all.size()) {
    const std::size_t end = std::min(all.find(';', start), all.size());
    if (end > start) out.push_back(core::ParseOverride(all.substr(start, end - start)));
    start = end + 1;
  }
  return out;
}

/// The demo's flight with `seed`, `duration_s` long (from the cache).
const std::string& Flight(int seed, double duration_s = FlightDuration()) {
  static std::map<std::pair<int, double>, std::string> dirs;
  const auto key = std::make_pair(seed, duration_s);
  auto it = dirs.find(key);
  if (it != dirs.end()) return it->second;
  sim::SimOptions o = sim::LoadSimOptions(DemoConfig());
  o.seed = seed;
  o.duration_s = duration_s;
  return dirs[key] = test::CachedFlight(o, "demo_flight_seed" + std::to_string(seed));
}

double SecondsIn(const core::Measurement& m, const std::string& dataset) {
  static std::map<std::string, core::Timestamp> start;
  if (!start.count(dataset))
    start[dataset] = sim::LoadSimOptions(dataset + "/config.yaml").start_time_ns;
  return static_cast<double>(core::StampOf(m) - start[dataset]) * 1e-9;
}

using Transform = std::function<bool(core::Measurement&)>;  // false: drop it

/// The demo's config on `dataset`, each measurement through `transform` (false drops it), up to
/// `end_s` into the flight.
test::ConfigRun RunDemo(const std::string& dataset, const Transform& transform,
                        double end_s = 1e9) {
  return test::RunConfig(
      DemoConfig(), dataset, Overrides(), transform, {},
      [&](const core::Measurement& m) { return SecondsIn(m, dataset) >= end_s; });
}

double Count(const std::map<std::string, double>& counters, const std::string& key) {
  const auto it = counters.find(key);
  return it == counters.end() ? 0.0 : it->second;
}

struct Figures {
  double ape = 0.0;
  double drift = 0.0;
  std::map<std::string, double> gnss;
};

/// Scores `run` against the ground truth of `dataset` (the flight it ran on).
Figures Score(const std::string& name, int seed, const std::string& dataset,
              const test::ConfigRun& run,
              const std::vector<double>& drift_lengths_m = {100, 200, 300, 400}) {
  if (std::getenv("FIELDSLAM_GNSS_OUTAGE_LOG") != nullptr)
    for (const auto& r : run.log->records())
      if (r.message.find("gnss") != std::string::npos) std::printf("  %s\n", r.message.c_str());
  const auto s = test::ScoreAgainstGroundTruth(dataset, run.trajectory, drift_lengths_m);
  Figures f;
  f.ape = s.ape.stats.rmse;
  f.drift = s.drift_percent;
  if (run.diagnostics.count("gnss")) f.gnss = run.diagnostics.at("gnss");
  std::printf(
      "seed %d %s: APE %.3f m, drift %.3f %%, gnss accepted %.0f rejected %.0f reacquired %.0f\n",
      seed, name.c_str(), f.ape, f.drift, Count(f.gnss, "accepted"), Count(f.gnss, "rejected"),
      Count(f.gnss, "reacquired"));
  return f;
}

/// The origin test runs the flight's first 30 s: the alignment (about 17 s) and the flight after
/// (FIELDSLAM_GNSS_ORIGIN_RUN_S overrides it).
double OriginRun() { return FromEnv("FIELDSLAM_GNSS_ORIGIN_RUN_S", 30.0); }

/// The first OriginRun() of a seed's flight, clean.
Figures CleanStart(int seed) {
  const std::string& dataset = Flight(seed);
  return Score("clean start", seed, dataset, RunDemo(dataset, {}, OriginRun()), {50});
}

class SimGnssOutage : public ::testing::TestWithParam<int> {};

// The fixture's setup (test/CMakeLists.txt, FLIGHTS): the flights of both seeds, once.
TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  for (int seed : {1, 2}) EXPECT_TRUE(std::filesystem::exists(Flight(seed) + "/groundtruth.tum"));
}

/// The run with no GNSS fix in [start_s, start_s + 30 s), scored.
Figures OutageRun(int seed, const std::string& dataset, double start_s,
                  std::size_t* rejected_after) {
  const test::ConfigRun run = RunDemo(dataset, [&](core::Measurement& m) {
    if (!std::holds_alternative<core::GnssFix>(m)) return true;
    const double t = SecondsIn(m, dataset);
    return t < start_s || t >= start_s + kOutageLengthS;
  });
  // Rejections in the 10 s after the outage: the fixes that should have re-acquired.
  const sim::SimOptions o = sim::LoadSimOptions(dataset + "/config.yaml");
  *rejected_after = 0;
  for (const auto& r : run.log->records()) {
    const auto at = r.message.find("gnss: fix at t=");
    if (at == std::string::npos || r.message.find(" rejected: ") == std::string::npos) continue;
    const double t =
        std::atof(r.message.c_str() + at + 15) - static_cast<double>(o.start_time_ns) * 1e-9;
    *rejected_after += t >= start_s + kOutageLengthS && t < start_s + kOutageLengthS + 10.0 ? 1 : 0;
  }
  Figures f = Score("outage of 30 s from " + std::to_string(start_s) + " s", seed, dataset, run);
  EXPECT_EQ(Count(f.gnss, "fixes"), Count(f.gnss, "accepted") + Count(f.gnss, "rejected") +
                                        Count(f.gnss, "unused_before_alignment"));
  return f;
}

// Tracker issue 32's bounds on the demo flight: within 0.3 m APE and 0.5 % drift with 30 s
// without fixes, and every good fix used again after it (at most one rejection in the 10 s after
// it: the simulator's outliers, p = 0.005 per fix). A gate that never re-acquired gave 1.5 m and
// 10.8 %; the demo's LiDAR at the 1.2 m source voxels drifted metres in the outage (seed 1:
// 1.11 m, 8.3 %). Seed 2 was not used while tuning (docs/GNSS.md).
TEST_P(SimGnssOutage, ThirtySecondsWithoutGnssOnTheDemoFlightWithin30cm) {
  const int seed = GetParam();
  std::size_t rejected_after = 0;
  const Figures f = OutageRun(seed, Flight(seed), OutageStart(), &rejected_after);
  EXPECT_LE(rejected_after, 1u);
  EXPECT_LT(f.ape, 0.3);
  EXPECT_LT(f.drift, 0.5);
}

TEST_P(SimGnssOutage, AFirstFixAKilometreOffIsNotTheOrigin) {
  const int seed = GetParam();
  const std::string& dataset = Flight(seed);
  const Figures clean = CleanStart(seed);
  bool first = true;
  const test::ConfigRun run = RunDemo(
      dataset,
      [&](core::Measurement& m) {
        auto* fix = std::get_if<core::GnssFix>(&m);
        if (fix != nullptr && first) {
          fix->latitude_deg += 0.009;  // about 1 km north
          first = false;
        }
        return true;
      },
      OriginRun());
  Figures f = Score("start, first fix 1 km off", seed, dataset, run, {50});
  EXPECT_LT(f.ape, 1.2 * clean.ape + 0.01) << "clean " << clean.ape;
  EXPECT_EQ(Count(f.gnss, "rejected"), Count(clean.gnss, "rejected") + 1.0) << "only the bad fix";
  const sim::SimOptions o = sim::LoadSimOptions(dataset + "/config.yaml");
  bool logged = false;
  for (const auto& r : run.log->records())
    logged = logged || r.message.find("ENU origin at the fix of t=" +
                                      core::FormatSeconds(o.start_time_ns + 200'000'000)) !=
                           std::string::npos;
  EXPECT_TRUE(logged) << "the second fix (the first good one) is the origin";
}

INSTANTIATE_TEST_SUITE_P(Seeds, SimGnssOutage, ::testing::Values(1, 2));

}  // namespace
}  // namespace fieldslam
