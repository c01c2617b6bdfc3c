// Stereo + IMU without GNSS on simulated canal and under-canopy forest flights: APE
// within 1 % of the distance travelled, and a 1 s camera blackout survived
// (configs/sim_stereo_imu.yaml, which does not depend on the world).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <utility>

#include "eval/evaluate.hpp"
#include "io/trajectory_io.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"
#include "test/backends/run_support.hpp"

namespace fieldslam {
namespace {

using test::Configs;

/// Seconds since the start of the flight.
double FlightSeconds(core::Timestamp stamp) {
  return static_cast<double>(stamp - sim::SimOptions{}.start_time_ns) * 1e-9;
}

/// RMSE and maximum of the APE errors of the poses after `t_s` seconds of flight.
std::pair<double, double> ErrorsAfter(const eval::EvalResult& ape, const core::Trajectory& est,
                                      double t_s) {
  double sum = 0.0, worst = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < ape.errors.size(); ++k) {
    if (FlightSeconds(est[ape.association.est_ids[k]].stamp_ns) <= t_s) continue;
    sum += ape.errors[k] * ape.errors[k];
    worst = std::max(worst, ape.errors[k]);
    ++n;
  }
  return {n > 0 ? std::sqrt(sum / n) : 0.0, worst};
}

/// configs/sim_canal_small.yaml for 15 s with the stereo camera, no LiDAR.
const std::string& Flight() {
  static const std::string dir = test::GenerateFlight(
      "sim_canal_small.yaml", "sim_canal_stereo_flight", [](sim::SimOptions& o) {
        o.duration_s = 15.0;
        o.lidar.enabled = false;
      });
  return dir;
}

eval::EvalResult Ape(const core::Trajectory& est) {
  eval::EvalOptions o;
  o.alignment.mode = eval::AlignmentMode::kSE3;
  return eval::Evaluate(io::ReadTum(Flight() + "/groundtruth.tum"), io::FromTrajectory(est, "e"),
                        o);
}

// The bound on the clear canal flight (APE within 1 % of the distance, configs/
// sim_stereo_imu.yaml as shipped) is checked on the loose run of
// VisualTight.SimCanalStereoImuApeLooseVsTight (test/backends/visual_tight_test.cpp): the same
// flight and the same estimator run (loose is the shipped coupling), made once instead of twice.

TEST(SimStereoImu, SurvivesAOneSecondCameraBlackout) {
  const std::string& dir = Flight();
  const auto dark = [](const core::Measurement& m) {
    if (std::string(core::KindOf(m)) != "stereo") return true;
    const double t = FlightSeconds(core::StampOf(m));
    return !(t >= 7.0 && t < 8.0);
  };
  const auto run = test::RunConfig(Configs() + "sim_stereo_imu.yaml", dir, {}, dark);
  const eval::EvalResult ape = Ape(run.trajectory);
  const double after = ErrorsAfter(ape, run.trajectory, 8.0).second;  // s into the flight
  std::printf(
      "sim canal, stereo + IMU, camera dark 7-8 s: APE %.3f m over %.1f m; max error "
      "after the blackout %.3f m\n",
      ape.stats.rmse, ape.ref_path_length_m, after);
  EXPECT_LE(ape.stats.rmse, 0.01 * ape.ref_path_length_m);
  EXPECT_LT(after, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Forest: configs/sim_forest.yaml (under-canopy arc 2 m above the ground between the trees,
// camera 10 deg down), shortened to 10 s (2 m/s after a 2.5 s ramp), stereo + IMU, no LiDAR.
// Rendering the trees costs ~0.37 s of CPU per stereo frame (37 s for the 101 frames), so each
// test generates the flight once and makes all its runs on it.
//
// The flight rests 2 s before it sets off (sim.trajectory.still_start_s), and the IMU's static
// initialization takes the first second. Before that still start existed the estimate began
// at 4.1 s: the static initialization took a still-looking window in steady flight (3.1-4.1 s;
// gyro bias 0.105 rad/s from the turn rate, velocity 0 at 2 m/s) as rest.

const std::string& ForestFlight() {
  static const std::string dir =
      test::GenerateFlight("sim_forest.yaml", "sim_forest_stereo_flight", [](sim::SimOptions& o) {
        o.duration_s = 10.0;
        o.lidar.enabled = false;
        o.camera.write_labels = false;
      });
  return dir;
}

// Only generates this file's flights into the flight cache: ctest runs it first (the
// <executable>_flights fixture, test/CMakeLists.txt), then the tests reading them.
TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  EXPECT_TRUE(std::filesystem::exists(Flight() + "/groundtruth.tum"));
  EXPECT_TRUE(std::filesystem::exists(ForestFlight() + "/groundtruth.tum"));
}

constexpr double kDarkFrom = 5.0, kDarkTo = 6.0;  // the blackout, s into the flight (full speed)

eval::EvalResult ForestApe(const core::Trajectory& est) {
  eval::EvalOptions o;
  o.alignment.mode = eval::AlignmentMode::kSE3;
  return eval::Evaluate(io::ReadTum(ForestFlight() + "/groundtruth.tum"),
                        io::FromTrajectory(est, "e"), o);
}

/// How many frames the visual frontend reported with `status` (ok, lost, reinitialized, ...).
double VisualCount(const test::ConfigRun& run, const std::string& status) {
  const auto it = run.diagnostics.find("visual");
  if (it == run.diagnostics.end()) return 0.0;
  const auto s = it->second.find(status);
  return s == it->second.end() ? 0.0 : s->second;
}

/// Prints the figures of one run (and the frontend's loss messages); returns the errors after
/// the blackout (RMSE, max).
std::pair<double, double> ReportForest(const char* what, const test::ConfigRun& run,
                                       const eval::EvalResult& ape) {
  const auto after = ErrorsAfter(ape, run.trajectory, kDarkTo);
  std::printf(
      "sim forest, stereo + IMU, no GNSS, %s: APE %.3f m over %.1f m (%.2f %%, %zu poses from "
      "%.1f s); after 6 s RMSE %.3f m, max %.3f m; visual frames %.0f: ok %.0f, lost %.0f, "
      "reinitialized %.0f\n",
      what, ape.stats.rmse, ape.ref_path_length_m, 100.0 * ape.stats.rmse / ape.ref_path_length_m,
      ape.errors.size(),
      run.trajectory.empty() ? 0.0 : FlightSeconds(run.trajectory.front().stamp_ns), after.first,
      after.second, VisualCount(run, "frames"), VisualCount(run, "ok"), VisualCount(run, "lost"),
      VisualCount(run, "reinitialized"));
  for (const auto& r : run.log->records())
    if (r.message.rfind("visual: frame", 0) == 0) std::printf("  %s\n", r.message.c_str());
  return after;
}

TEST(SimStereoImu, ForestApeWithinOnePercentAndOneSecondGapSurvived) {
  const std::string config = Configs() + "sim_stereo_imu.yaml";
  const std::string& dir = ForestFlight();

  const auto clear = test::RunConfig(config, dir);
  const eval::EvalResult ape = ForestApe(clear.trajectory);
  ReportForest("all frames", clear, ape);
  EXPECT_LE(ape.stats.rmse, 0.01 * ape.ref_path_length_m);
  EXPECT_EQ(VisualCount(clear, "lost"), 0.0) << "tracking lost under the canopy";

  // The camera stops sending for 1 s (5-6 s, at full speed).
  const auto gap = test::RunConfig(config, dir, {}, [](const core::Measurement& m) {
    if (std::string(core::KindOf(m)) != "stereo") return true;
    const double t = FlightSeconds(core::StampOf(m));
    return !(t >= kDarkFrom && t < kDarkTo);
  });
  const eval::EvalResult ape_gap = ForestApe(gap.trajectory);
  const auto after = ReportForest("no frames 5-6 s", gap, ape_gap);
  EXPECT_LE(ape_gap.stats.rmse, 0.01 * ape_gap.ref_path_length_m);
  EXPECT_LE(after.second, 0.01 * ape_gap.ref_path_length_m) << "not recovered after the gap";
  EXPECT_EQ(VisualCount(gap, "lost"), 0.0) << "tracking lost after the gap";
}

/// test::RunConfig, but every stereo frame in [dark_from_s, dark_to_s) of the flight is
/// delivered with black images (a covered lens or a failed exposure, unlike a camera that stops
/// sending).
test::ConfigRun RunWithBlackFrames(const std::string& config, const std::string& dataset,
                                   double dark_from_s, double dark_to_s) {
  test::ConfigRun run;
  const auto eo = core::LoadConfigSection<backends::EstimatorOptions>(config, "estimator", {});
  const auto wo = core::LoadConfigSection<backends::WindowOptions>(config, "backend", {});
  const auto dataset_options = core::LoadConfigSection<io::DatasetOptions>(config, "dataset", {});
  frontends::FrontendSetup setup;
  setup.load_section = [&](const std::string& section, const core::VisitFn& visit) {
    core::LoadYamlSection(config, section, {}, visit);
  };
  setup.calibration = io::InspectDataset(dataset, dataset_options).calibration;
  setup.logger = run.log;
  backends::Estimator estimator(
      eo, wo, frontends::DefaultFrontendRegistry().CreateAll(eo.frontends, setup), run.log);
  auto source = io::OpenDataset(dataset, dataset_options, run.log);
  while (auto m = source->Next()) {
    const auto* frame = std::get_if<std::shared_ptr<const core::StereoFrame>>(&*m);
    const double t = FlightSeconds(core::StampOf(*m));
    if (frame && *frame && t >= dark_from_s && t < dark_to_s) {
      auto black = std::make_shared<core::StereoFrame>(**frame);
      std::fill(black->left.pixels.begin(), black->left.pixels.end(), std::uint8_t{0});
      std::fill(black->right.pixels.begin(), black->right.pixels.end(), std::uint8_t{0});
      estimator.Feed(core::Measurement(std::shared_ptr<const core::StereoFrame>(black)));
      continue;
    }
    estimator.Feed(*m);
  }
  estimator.Finish();
  run.trajectory = estimator.Trajectory();
  run.diagnostics = test::CountersAsMaps(estimator.Diagnostics());
  return run;
}

// One second of black images: every black frame is lost and the IMU prediction carries the
// pose. It catches an IMU prediction that is not integrated to the asked stamp: the trajectory
// then stands still while the images are black.
TEST(SimStereoImu, ForestSurvivesOneSecondOfBlackImages) {
  const std::string config = Configs() + "sim_stereo_imu.yaml";
  const auto black = RunWithBlackFrames(config, ForestFlight(), kDarkFrom, kDarkTo);
  const eval::EvalResult ape = ForestApe(black.trajectory);
  const auto after = ReportForest("black frames 5-6 s", black, ape);
  EXPECT_LE(ape.stats.rmse, 0.01 * ape.ref_path_length_m);
  EXPECT_LE(after.second, 0.01 * ape.ref_path_length_m);
  // Every black frame is lost; the first image after restarts the map.
  EXPECT_EQ(VisualCount(black, "lost"), 10.0);  // 10 Hz camera, 1 s
  EXPECT_EQ(VisualCount(black, "reinitialized"), 1.0);
}

}  // namespace
}  // namespace fieldslam
