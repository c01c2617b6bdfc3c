// Tight visual-inertial coupling: the tracked landmarks' stereo observations as
// reprojection factors in the window (visual_frontend.coupling: tight), measured against the
// loose relative poses on the simulated canal (stereo + IMU, no GNSS), the still EuRoC excerpt
// and KITTI 06 (stereo only).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "eval/evaluate.hpp"
#include "io/trajectory_io.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"
#include "test/backends/run_support.hpp"
#include "test/support/data.hpp"

namespace fieldslam {
namespace {

using test::Configs;

const std::vector<core::ConfigOverride> kTight = {{"visual_frontend.coupling", "tight"}};
const std::vector<core::ConfigOverride> kLoose = {{"visual_frontend.coupling", "loose"}};

/// configs/sim_canal_small.yaml for 15 s with the stereo camera, no LiDAR.
const std::string& Flight() {
  static const std::string dir = test::GenerateFlight(
      "sim_canal_small.yaml", "sim_canal_tight_flight", [](sim::SimOptions& o) {
        o.duration_s = 15.0;
        o.lidar.enabled = false;
      });
  return dir;
}

// Only generates this file's flights into the flight cache: ctest runs it first (the
// <executable>_flights fixture, test/CMakeLists.txt), then the tests reading them.
TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  EXPECT_TRUE(std::filesystem::exists(Flight() + "/groundtruth.tum"));
}

eval::EvalResult SimApe(const core::Trajectory& est) {
  eval::EvalOptions o;
  o.alignment.mode = eval::AlignmentMode::kSE3;
  return eval::Evaluate(io::ReadTum(Flight() + "/groundtruth.tum"), io::FromTrajectory(est, "e"),
                        o);
}

/// Mean window solve time per keyframe, ms.
double SolveMsPerKeyframe(const test::ConfigRun& run) {
  const auto& t = run.timing.at("backend").at("solve");
  return t.count > 0 ? t.total_ms / static_cast<double>(t.count) : 0.0;
}

double Count(const test::ConfigRun& run, const std::string& module, const std::string& key) {
  auto m = run.diagnostics.find(module);
  if (m == run.diagnostics.end()) return 0.0;
  auto k = m->second.find(key);
  return k == m->second.end() ? 0.0 : k->second;
}

TEST(VisualTight, SimCanalStereoImuApeLooseVsTight) {
  const auto loose = test::RunConfig(Configs() + "sim_stereo_imu.yaml", Flight(), kLoose);
  const auto tight = test::RunConfig(Configs() + "sim_stereo_imu.yaml", Flight(), kTight);
  const eval::EvalResult a_loose = SimApe(loose.trajectory);
  const eval::EvalResult a_tight = SimApe(tight.trajectory);
  const double length = a_tight.ref_path_length_m;
  std::printf(
      "sim canal, stereo + IMU, no GNSS, over %.1f m: loose APE %.3f m (%.2f %%, solve %.1f ms "
      "per keyframe), tight APE %.3f m (%.2f %%, solve %.1f ms per keyframe, %.0f landmarks, "
      "%.0f landmark factors removed)\n",
      length, a_loose.stats.rmse, 100.0 * a_loose.stats.rmse / length, SolveMsPerKeyframe(loose),
      a_tight.stats.rmse, 100.0 * a_tight.stats.rmse / length, SolveMsPerKeyframe(tight),
      Count(tight, "backend", "landmarks_added"),
      Count(tight, "backend", "landmark_factors_removed"));
  EXPECT_GT(Count(tight, "backend", "landmarks_added"), 100.0);
  EXPECT_LE(a_tight.stats.rmse, 0.01 * length) << "tight coupling: APE above 1 % of the distance";
  // The loose run is configs/sim_stereo_imu.yaml as shipped (loose is its coupling): the bound
  // of stereo + IMU without GNSS on the clear canal flight (it was the separate test
  // SimStereoImu.ApeWithinOnePercentOfTheDistance, which made this same run a second time).
  EXPECT_LE(a_loose.stats.rmse, 0.01 * length)
      << "loose coupling (shipped configs/sim_stereo_imu.yaml): APE above 1 % of the distance";
}

TEST(VisualTight, SimCanalTightSurvivesAOneSecondCameraBlackout) {
  const std::string& dir = Flight();
  const core::Timestamp t0 = sim::SimOptions{}.start_time_ns;
  const auto dark = [t0](const core::Measurement& m) {
    if (std::string(core::KindOf(m)) != "stereo") return true;
    const double t = static_cast<double>(core::StampOf(m) - t0) * 1e-9;
    return !(t >= 7.0 && t < 8.0);
  };
  const auto run = test::RunConfig(Configs() + "sim_stereo_imu.yaml", dir, kTight, dark);
  const eval::EvalResult ape = SimApe(run.trajectory);
  double after = 0.0;
  for (std::size_t i = 0; i < ape.errors.size(); ++i)
    if (ape.error_times_s[i] > 8.0) after = std::max(after, ape.errors[i]);
  std::printf(
      "sim canal, stereo + IMU, tight, camera dark 7-8 s: APE %.3f m over %.1f m (%.2f %%); max "
      "error after the blackout %.3f m\n",
      ape.stats.rmse, ape.ref_path_length_m, 100.0 * ape.stats.rmse / ape.ref_path_length_m, after);
  EXPECT_LE(ape.stats.rmse, 0.01 * ape.ref_path_length_m);
  EXPECT_LT(after, 1.0);
}

/// Largest distance of the per-frame trajectory from its start, m.
double WorstDrift(const core::Trajectory& t) {
  double worst = 0.0;
  const Eigen::Vector3d start = t.front().T_world_body.translation;
  for (const auto& p : t) worst = std::max(worst, (p.T_world_body.translation - start).norm());
  return worst;
}

TEST(VisualTight, EurocStillTightHoldsPosition) {
  FIELDSLAM_REQUIRE_SHARED_DATA("euroc_v101_excerpt/groundtruth_tum.txt");
  const std::string data = test::SharedDataPath("euroc_v101_excerpt");
  auto with = [](std::vector<core::ConfigOverride> o) {
    o.push_back({"dataset.duration_s", "2.5"});
    return o;
  };
  const auto loose = test::RunConfig(Configs() + "euroc_stereo_imu.yaml", data, with(kLoose));
  const auto tight = test::RunConfig(Configs() + "euroc_stereo_imu.yaml", data, with(kTight));
  ASSERT_GE(tight.trajectory.size(), 10u);
  EXPECT_EQ(tight.trajectory.size(), loose.trajectory.size());
  std::printf(
      "EuRoC V1_01 still, stereo + IMU: loose within %.2f cm of the start (solve %.1f ms per "
      "keyframe), tight within %.2f cm (solve %.1f ms per keyframe, %.0f landmarks)\n",
      100.0 * WorstDrift(loose.trajectory), SolveMsPerKeyframe(loose),
      100.0 * WorstDrift(tight.trajectory), SolveMsPerKeyframe(tight),
      Count(tight, "backend", "landmarks_added"));
  EXPECT_LE(WorstDrift(tight.trajectory), 0.02);
}

TEST(VisualTight, KittiStereoOnlyTightMeetsTheApeBound) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/poses/06.txt");
  const std::string data = test::SharedDataPath("kitti06_stereo");
  io::TrajectoryTable gt = io::ReadKitti(test::SharedDataPath("kitti06_stereo/poses/06.txt"));
  // The sequence has no times.txt: frames are stamped by index at 10 Hz; so is the truth here.
  for (std::size_t i = 0; i < gt.size(); ++i) {
    gt.stamps_s.push_back(0.1 * static_cast<double>(i));
    gt.stamps_ns.push_back(static_cast<core::Timestamp>(i) * 100000000LL);
  }
  eval::EvalOptions o;
  o.alignment.mode = eval::AlignmentMode::kSE3;  // associated by stamp
  const auto loose = test::RunConfig(Configs() + "kitti_stereo.yaml", data, kLoose);
  const auto tight = test::RunConfig(Configs() + "kitti_stereo.yaml", data, kTight);
  ASSERT_GE(tight.trajectory.size(), 50u);  // one pose per frame (the first may be missing)
  EXPECT_EQ(tight.trajectory.size(), loose.trajectory.size());
  const double ape_loose =
      eval::Evaluate(gt, io::FromTrajectory(loose.trajectory, "est"), o).stats.rmse;
  const double ape_tight =
      eval::Evaluate(gt, io::FromTrajectory(tight.trajectory, "est"), o).stats.rmse;
  std::printf(
      "KITTI 06 frames 0-50, stereo only: loose APE %.3f m (solve %.1f ms per keyframe), tight "
      "APE %.3f m (solve %.1f ms per keyframe, %.0f landmarks)\n",
      ape_loose, SolveMsPerKeyframe(loose), ape_tight, SolveMsPerKeyframe(tight),
      Count(tight, "backend", "landmarks_added"));
  EXPECT_LE(ape_tight, 0.3);
  // Real data: the tight window (every landmark observation, bearings estimated) must beat the
  // loose relative poses.
  EXPECT_LT(ape_tight, ape_loose) << "tight coupling no better than loose on KITTI 06";
}

}  // namespace
}  // namespace fieldslam
