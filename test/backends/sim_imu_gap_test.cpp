// IMU faults on the demo's sensor set (apps/demo_config.hpp: LiDAR-inertial + GNSS over the
// canal): IMU gaps of 1, 5 and 30 s cut out of mav0/imu0/data.csv, and an IMU clock that jumps
// 2 s back for the rest of the file. Before issue 32 these ended `fieldslam run` with exit 7
// ("ImuFactor: preintegration covariance is not positive definite") or degraded it to metres
// (the held last sample preintegrated over the gap); the gap now ends the IMU interval
// (imu.max_gap_s), the keyframes across it get the gap motion prior, preintegration restarts
// after it, and the reader re-bases the jumped clock with one warning.
// The flight is the demo's, 42 s instead of 155 s (5 s still, out along the canal, the turn at
// about 23 s, back): the same failures and the same fix at a quarter of the test time. The gaps
// start at 9 s, so the 30 s gap spans the turn. Seed 1 was used while tuning imu.gap_*, seed 2
// was not (its figures were first run with the bounds below already set).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "apps/demo_config.hpp"
#include "core/atomic_file.hpp"
#include "test/backends/run_support.hpp"

namespace fieldslam {
namespace {

namespace fs = std::filesystem;

constexpr double kFlightS = 42.0;
constexpr double kGapStartS = 9.0;

/// The demo's experiment (RunConfig reads its estimator sections), written to a temp file.
const std::string& DemoConfig() {
  static const std::string path = [] {
    const fs::path p = fs::temp_directory_path() /
                       ("fieldslam_imu_gap_demo_" + std::to_string(::getpid()) + ".yaml");
    core::WriteFileAtomically(p.string(), apps::kDemoConfigYaml);
    return p.string();
  }();
  return path;
}

std::string Flight(int seed) {
  sim::SimOptions o = sim::LoadSimOptions(DemoConfig());
  o.duration_s = kFlightS;
  o.seed = seed;
  return test::CachedFlight(o, "demo flight 42 s, seed " + std::to_string(seed));
}

TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  for (int seed : {1, 2}) EXPECT_TRUE(fs::exists(Flight(seed) + "/groundtruth.tum"));
}

/// A scratch copy of `flight` whose imu0/data.csv is `edit`ed row by row (return false to drop
/// a row); every other file is a link to the cached flight. Removed with the object.
class EditedImuFlight {
 public:
  EditedImuFlight(const std::string& flight, const std::string& name,
                  const std::function<bool(std::int64_t& stamp_ns, double t_s)>& edit)
      : dir_(fs::temp_directory_path() / ("fieldslam_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(dir_);
    const fs::path src(flight);
    fs::create_directories(dir_ / "mav0" / "imu0");
    for (const auto& e : fs::directory_iterator(src))
      if (e.path().filename() != "mav0") fs::create_symlink(e.path(), dir_ / e.path().filename());
    for (const auto& e : fs::directory_iterator(src / "mav0"))
      if (e.path().filename() != "imu0")
        fs::create_symlink(e.path(), dir_ / "mav0" / e.path().filename());
    fs::create_symlink(src / "mav0" / "imu0" / "sensor.yaml",
                       dir_ / "mav0" / "imu0" / "sensor.yaml");
    std::ifstream in(src / "mav0" / "imu0" / "data.csv");
    std::ofstream out(dir_ / "mav0" / "imu0" / "data.csv");
    std::string line;
    std::int64_t first = -1;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') {
        out << line << '\n';
        continue;
      }
      const std::size_t comma = line.find(',');
      std::int64_t stamp = std::stoll(line.substr(0, comma));
      if (first < 0) first = stamp;
      if (!edit(stamp, core::ToSeconds(stamp - first))) continue;
      out << stamp << line.substr(comma) << '\n';
    }
  }
  ~EditedImuFlight() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string dir() const { return dir_.string(); }
  std::string csv() const { return (dir_ / "mav0" / "imu0" / "data.csv").string(); }

 private:
  fs::path dir_;
};

struct GapRun {
  double ape_m = 0.0;
  test::ConfigRun run;
};

GapRun RunOn(const std::string& dataset) {
  GapRun r;
  r.run = test::RunConfig(DemoConfig(), dataset);
  r.ape_m = test::ScoreAgainstGroundTruth(dataset, r.run.trajectory, {10.0}).ape.stats.rmse;
  return r;
}

double Counter(const test::ConfigRun& run, const std::string& key) {
  const auto m = run.diagnostics.find("imu");
  if (m == run.diagnostics.end()) return 0.0;
  const auto it = m->second.find(key);
  return it == m->second.end() ? 0.0 : it->second;
}

// One flight per seed, every gap cut from it: the run goes on through the gap from the LiDAR
// and GNSS, and restarts the IMU after it.
void GapsSurvived(int seed) {
  const std::string flight = Flight(seed);
  // APE bounds (m) per gap length (s); 5 s is the 0.5 m.
  const std::vector<std::pair<double, double>> cases = {{1.0, 0.3}, {5.0, 0.5}, {30.0, 1.0}};
  for (const auto& [gap_s, bound_m] : cases) {
    const EditedImuFlight cut(flight, "imu_gap_" + std::to_string(seed), [&](auto&, double t) {
      return t < kGapStartS || t >= kGapStartS + gap_s;
    });
    GapRun r;
    ASSERT_NO_THROW(r = RunOn(cut.dir())) << "seed " << seed << ", gap " << gap_s << " s";
    std::printf("demo flight %.0f s, seed %d, IMU gap %.0f s at %.0f s: APE %.3f m\n", kFlightS,
                seed, gap_s, kGapStartS, r.ape_m);
    EXPECT_LT(r.ape_m, bound_m) << "seed " << seed << ", gap " << gap_s << " s";
    EXPECT_EQ(Counter(r.run, "gaps_ended"), 1.0);
    EXPECT_EQ(Counter(r.run, "restarts"), 1.0);
    EXPECT_GT(Counter(r.run, "gap_priors"), 0.0);
    EXPECT_TRUE(r.run.log->Contains("imu.max_gap_s", core::LogLevel::kWarning));
  }
}

TEST(SimImuGap, GapsOf1And5And30sAreSurvivedSeed1) { GapsSurvived(1); }
TEST(SimImuGap, GapsOf1And5And30sAreSurvivedSeed2) { GapsSurvived(2); }

// The IMU clock jumps 2 s back at 20 s and runs on from there: one warning naming the file and
// the stamp (not one per row), the stamps re-based, the run as good as without the fault.
TEST(SimImuGap, AClockJumpingBackIsOneWarningAndTheStreamIsResynchronised) {
  const std::string flight = Flight(1);
  std::int64_t jump_stamp = 0;
  const EditedImuFlight jumped(flight, "imu_jump", [&](std::int64_t& stamp, double t) {
    if (t >= 20.0) {
      stamp -= core::FromSeconds(2.0);
      if (jump_stamp == 0) jump_stamp = stamp;
    }
    return true;
  });
  GapRun r;
  ASSERT_NO_THROW(r = RunOn(jumped.dir()));
  int file_warnings = 0;
  bool names_the_stamp = false;
  for (const auto& rec : r.run.log->records()) {
    if (rec.level < core::LogLevel::kWarning || rec.message.find(jumped.csv()) == std::string::npos)
      continue;
    ++file_warnings;
    names_the_stamp =
        names_the_stamp || (rec.message.find(std::to_string(jump_stamp)) != std::string::npos &&
                            rec.message.find("clock jumps back") != std::string::npos);
  }
  std::printf(
      "demo flight %.0f s, seed 1, IMU clock 2 s back at 20 s: APE %.3f m, %d warnings "
      "on the file\n",
      kFlightS, r.ape_m, file_warnings);
  EXPECT_EQ(file_warnings, 1);
  EXPECT_TRUE(names_the_stamp);
  EXPECT_EQ(Counter(r.run, "gaps_ended"), 0.0);  // re-based: no gap left
  EXPECT_LT(r.ape_m, 0.15);
}

}  // namespace
}  // namespace fieldslam
