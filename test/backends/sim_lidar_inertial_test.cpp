// LiDAR through the estimator on a simulated 600 m canal flight: LiDAR-inertial without GNSS
// (KITTI-metric drift and APE), with the simulator's GNSS, the degeneracy of the canal, and no
// jumps on its straight stretches. Each test prints per-frame and keyframe-only figures, the
// worst frame-to-frame step error and a digest of the trajectory (equal digests: bit-identical
// runs). FIELDSLAM_SIM_LIDAR_OVERRIDES="key=value;..." measures variants. The figures and how
// the configs' settings were chosen: docs/LIDAR_CANAL.md and docs/experiments.md.
// Cause (test/frontends/lidar/sim_canal_test.cpp): the 16-ring sensor, tilted 30 deg and flown
// below the bank tops, sees only the two bank slopes within 4-9 m, so the canal axis is nearly
// unobservable (6x6 mode fraction 0.002-0.02) and ICP's remapping holds it at the prediction.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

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
  double max_step_error_m = 0.0;           ///< max |step_est - step_gt| frame to frame, m.
  double max_step_error_straight_m = 0.0;  ///< the same on the straight stretches, m.
  std::size_t straight_frames = 0;
  double worst_step_time_s = 0.0;  ///< When the worst step was, s from the start.
};

/// Centreline positions of the flight's canal and whether the canal is straight there
/// (heading change below 1/250 rad/m within +-3 m; ground_truth/canal_profile.csv).
struct Centreline {
  std::vector<Eigen::Vector2d> xy;
  std::vector<bool> straight;
  bool StraightAt(const Eigen::Vector3d& p) const {
    std::size_t best = 0;
    for (std::size_t i = 1; i < xy.size(); ++i)
      if ((xy[i] - p.head<2>()).squaredNorm() < (xy[best] - p.head<2>()).squaredNorm()) best = i;
    return !straight.empty() && straight[best];
  }
};

const Centreline& Canal() {
  static const Centreline c = [] {
    Centreline c;
    std::ifstream in(Flight() + "/ground_truth/canal_profile.csv");
    std::string line;
    std::getline(in, line);
    std::vector<double> heading;
    while (std::getline(in, line)) {
      std::istringstream row(line);
      std::string f[4];
      for (auto& v : f) std::getline(row, v, ',');
      c.xy.emplace_back(std::stod(f[1]), std::stod(f[2]));
      heading.push_back(std::stod(f[3]));
    }
    for (std::size_t i = 0; i < heading.size(); ++i) {
      double worst = 0.0;
      for (std::size_t j = std::max<std::size_t>(i, 4) - 3;
           j <= std::min(i + 3, heading.size() - 1); ++j)
        worst = std::max(worst, std::abs(std::remainder(heading[j] - heading[j - 1], 2 * M_PI)));
      c.straight.push_back(worst <= 1.0 / 250.0);
    }
    return c;
  }();
  return c;
}

/// Extra `key=value` overrides from FIELDSLAM_SIM_LIDAR_OVERRIDES (';'-separated), for
/// measuring variants without editing the configs; none by default.
std::vector<core::ConfigOverride> Overrides() {
  std::vector<core::ConfigOverride> out;
  const char* env = std::getenv("FIELDSLAM_SIM_LIDAR_OVERRIDES");
  std::istringstream list(env != nullptr ? env : "");
  std::string item;
  while (std::getline(list, item, ';'))
    if (!item.empty()) out.push_back(core::ParseOverride(item));
  return out;
}

Scores Score(const core::Trajectory& est) {
  const test::TrajectoryScore scored =
      test::ScoreAgainstGroundTruth(Flight(), est, {100, 200, 300, 400});
  const eval::EvalResult& ape = scored.ape;
  Scores s;
  s.ape = ape.stats.rmse;
  s.path_m = ape.ref_path_length_m;
  s.drift_percent = scored.drift_percent;
  // Jumps: the frame-to-frame position step against the truth's (alignment-free but for the
  // rotation, which does not change a step's length).
  for (std::size_t k = 1; k < ape.est_positions.size(); ++k) {
    const double e = ((ape.est_positions[k] - ape.est_positions[k - 1]) -
                      (ape.ref_positions[k] - ape.ref_positions[k - 1]))
                         .norm();
    if (e > s.max_step_error_m && !ape.error_times_s.empty())
      s.worst_step_time_s = ape.error_times_s[k];
    s.max_step_error_m = std::max(s.max_step_error_m, e);
    // The first 2 s of the estimate are its start-up (speed prior, GNSS alignment converging:
    // a smooth speed error of up to 0.14 m per frame, not a jump); they are left out there.
    const bool started = ape.error_times_s.empty() || ape.error_times_s[k] >= 2.0;
    if (started && Canal().StraightAt(ape.ref_positions[k])) {
      s.max_step_error_straight_m = std::max(s.max_step_error_straight_m, e);
      ++s.straight_frames;
    }
  }
  return s;
}

/// The optimized keyframes alone (no per-frame odometry placement between them).
core::Trajectory KeyframeTrajectory(const test::ConfigRun& run) {
  core::Trajectory out;
  for (const auto& k : run.keyframes) out.push_back({k.state.stamp_ns, k.state.T_world_body});
  return out;
}

/// Prints per-frame and keyframe-only scores and the keyframe count; returns per-frame.
/// The written trajectory from the first keyframe on: the estimate starts there. The frames
/// before it (counted in the backend's "frames_before_first_keyframe") are placed with the
/// LiDAR odometry alone, which ran without the IMU while it initialized (the simulated flight
/// starts in motion); their error is printed, not bounded.
core::Trajectory FromFirstKeyframe(const test::ConfigRun& run) {
  core::Trajectory out;
  for (const auto& p : run.trajectory)
    if (!run.keyframes.empty() && p.stamp_ns >= run.keyframes.front().state.stamp_ns)
      out.push_back(p);
  return out;
}

Scores Report(const char* what, const test::ConfigRun& run) {
  const Scores all = Score(run.trajectory);
  std::printf(
      "sim canal, %s: every written frame APE %.3f m (%.0f frames before the first "
      "keyframe)\n",
      what, all.ape, run.diagnostics.at("backend").at("frames_before_first_keyframe"));
  const Scores s = Score(FromFirstKeyframe(run));
  const Scores k = Score(KeyframeTrajectory(run));
  const auto& lidar = run.diagnostics.at("lidar");
  const auto count = [&](const char* key) { return lidar.count(key) ? lidar.at(key) : 0.0; };
  std::printf(
      "sim canal %.0f m, %s: APE %.3f m, KITTI drift %.3f %% (keyframes only: APE %.3f m, "
      "drift %.3f %%); %zu keyframes of %.0f scans, %.0f degenerate; worst frame-to-frame "
      "step error %.3f m, %.3f m on the straight stretches (%zu frames)\n",
      s.path_m, what, s.ape, s.drift_percent, k.ape, k.drift_percent, run.keyframes.size(),
      count("scans"), count("degenerate_scans"), s.max_step_error_m, s.max_step_error_straight_m,
      s.straight_frames);
  // Repeatability: a digest of every written pose (equal digests = bit-identical runs here).
  double digest = 0.0;
  for (std::size_t i = 0; i < run.trajectory.size(); ++i)
    digest += static_cast<double>(i % 97 + 1) * run.trajectory[i].T_world_body.translation.sum();
  std::printf("  worst step at %.1f s; poor fits %.0f, recovered %.0f; trajectory digest %.17g\n",
              s.worst_step_time_s, count("poor_fits"), count("recovered"), digest);
  return s;
}

/// Stamp of the flight's last scan (mav0/lidar0/data.csv: "stamp,file" lines), ns; 0 if none.
core::Timestamp LastScanStamp() {
  std::ifstream in(Flight() + "/mav0/lidar0/data.csv");
  std::string line;
  core::Timestamp last = 0;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') last = std::stoll(line.substr(0, line.find(',')));
  return last;
}

// The canal is straight (radius > 250 m within +-3 m) on 223 of the frames after the start-up:
// the flagged modes there are the canal axis (test/frontends/lidar/sim_canal_test.cpp), and the
// estimate must not jump. The 0.1 m bound is well above the few mm the test prints and well
// below the odometry's own lateral noise, which a frame placed between keyframes would carry.
TEST(SimLidarInertial, WithGnssApeBelow20cmAndNoJumpOnTheStraightStretch) {
  // The data end at the last scan's stamp (its sweep's IMU samples and later fixes dropped), so
  // that scan is still held for its IMU deskew when the data end: Finish must register it.
  const core::Timestamp last_scan = LastScanStamp();
  ASSERT_GT(last_scan, 0);
  const auto run = test::RunConfig(
      Configs() + "lidar_inertial_gnss.yaml", Flight(), Overrides(),
      [last_scan](const core::Measurement& m) { return core::StampOf(m) <= last_scan; });
  const Scores s = Report("LiDAR-inertial + GNSS", run);
  EXPECT_LE(s.ape, 0.2);
  // Every registered scan is written, the last one too (held until Finish).
  const auto& lidar = run.diagnostics.at("lidar");
  const double skipped = lidar.count("skipped") ? lidar.at("skipped") : 0.0;
  EXPECT_EQ(static_cast<double>(run.trajectory.size()), lidar.at("scans") - skipped);
  EXPECT_GT(lidar.count("imu_deskewed") ? lidar.at("imu_deskewed") : 0.0, 0.0);
  ASSERT_GT(s.straight_frames, 50u);
  EXPECT_LE(s.max_step_error_straight_m, 0.1);
  // The run log says when the LiDAR became degenerate, once per stretch (hysteresis: single
  // scans flip back and forth on the canal, and without it every flip would be logged).
  int entered = 0;
  for (const auto& r : run.log->records())
    entered += r.message.find("is degenerate;") != std::string::npos ? 1 : 0;
  std::printf("degenerate stretches logged: %d\n", entered);
  EXPECT_GE(entered, 1);
  EXPECT_LE(entered, 20);
}

// The same without GNSS (configs/lidar_inertial.yaml): KITTI drift within 0.3 % and APE within
// 1 m, and no jump on the straight stretches where the LiDAR is degenerate along the axis. The
// bounds hold on this flight, not on every seed (docs/LIDAR_CANAL.md): without GNSS the axis
// rests on the IMU wherever no bush or bend constrains it.
TEST(SimLidarInertial, WithoutGnssDriftAndApeBoundedAndNoJumpOnTheStraightStretch) {
  const auto run = test::RunConfig(Configs() + "lidar_inertial.yaml", Flight(), Overrides());
  const Scores s = Report("LiDAR-inertial, no GNSS", run);
  EXPECT_LE(s.drift_percent, 0.3);
  EXPECT_LE(s.ape, 1.0);
  ASSERT_GT(s.straight_frames, 50u);
  EXPECT_LE(s.max_step_error_straight_m, 0.15);
  const auto& lidar = run.diagnostics.at("lidar");
  EXPECT_GT(lidar.count("degenerate_scans") ? lidar.at("degenerate_scans") : 0.0, 100.0);
}

// False loops in a world of look-alike places: the canal's banks repeat along its axis, and
// without GNSS and with the proximity search off (search_radius_m 0) every closure would have
// to come from place recognition. Scan Context matches look-alike stretches and the
// registration accepts them (its weak modes hold the axis at the guess); the guard must keep
// every wrong one out of the graph: each closure it hands pairs keyframes truly at one place
// (within 4 m), and the estimate is the one without loop closure to 1 cm otherwise.
TEST(SimLidarInertial, WithoutGnssLookAlikePlacesNeverMoveTheEstimate) {
  test::OnlinePoses online;
  const test::EstimatorHook hook = online.Hook();
  std::vector<core::ConfigOverride> overrides = Overrides();
  overrides.push_back(core::ParseOverride("lidar_frontend.loop_closure.enabled=true"));
  overrides.push_back(core::ParseOverride("lidar_frontend.loop_closure.search_radius_m=0"));
  const auto run =
      test::RunConfig(Configs() + "lidar_inertial.yaml", Flight(), overrides, {}, hook);
  std::vector<core::ConfigOverride> off = Overrides();
  off.push_back(core::ParseOverride("lidar_frontend.loop_closure.enabled=false"));
  const auto without = test::RunConfig(Configs() + "lidar_inertial.yaml", Flight(), off);
  // Every handed closure against the ground truth.
  const io::TrajectoryTable gt = io::ReadTum(Flight() + "/groundtruth.tum");
  const auto truth_at = [&gt](double t_s) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < gt.size(); ++i)
      if (std::abs(gt.stamps_s[i] - t_s) < std::abs(gt.stamps_s[best] - t_s)) best = i;
    return gt.position(best);
  };
  int handed = 0, wrong = 0;
  double worst_m = 0.0, latest_to_s = 0.0;
  for (const auto& r : run.log->records()) {
    const std::string& m = r.message;
    if (m.find("by place recognition (consistent") == std::string::npos) continue;
    double to_s = 0.0, from_s = 0.0;
    ASSERT_EQ(std::sscanf(m.c_str(),
                          "lidar: loop closure of the keyframe at t=%lf s with the one at t=%lf",
                          &to_s, &from_s),
              2)
        << m;
    const double d = (truth_at(to_s) - truth_at(from_s)).norm();
    worst_m = std::max(worst_m, d);
    wrong += d > 4.0 ? 1 : 0;
    latest_to_s = std::max(latest_to_s, to_s);
    ++handed;
  }
  const core::Trajectory online_keyframes = online.Trajectory();
  const int revised = online.RevisedAfterLeavingTheWindow();
  const Scores online_s = Score(online_keyframes);
  const Scores with_s = Score(FromFirstKeyframe(run));
  const Scores without_s = Score(FromFirstKeyframe(without));
  const auto& lidar = run.diagnostics.at("lidar");
  const auto& backend = run.diagnostics.at("backend");
  const auto value = [](const std::map<std::string, double>& m, const char* k) {
    return m.count(k) ? m.at(k) : 0.0;
  };
  std::printf(
      "sim canal %.0f m, no GNSS, place recognition only: %.0f candidates (%.0f implausible "
      "against the estimate's drift), %d closures through "
      "the guard (worst %.2f m apart in truth, %d wrong, the last at t=%.1f s of %.1f s), %.0f "
      "online global solves, %d keyframes revised before the end; APE online %.3f m, final "
      "%.3f m, without loop closure %.3f m\n",
      with_s.path_m, value(lidar, "loop_place_candidates"), value(lidar, "loop_place_implausible"),
      handed, worst_m, wrong, latest_to_s - gt.stamps_s.front(),
      gt.stamps_s.back() - gt.stamps_s.front(), value(backend, "global_solves_applied"), revised,
      online_s.ape, with_s.ape, without_s.ape);
  EXPECT_GE(value(lidar, "loop_place_candidates"), 20.0);  // look-alikes that passed registration
  EXPECT_EQ(wrong, 0);
  if (handed == 0) {
    EXPECT_NEAR(with_s.ape, without_s.ape, 0.01);
  }
}

// The online estimate (backend.final_batch: false: each keyframe as it leaves the window), what
// an embedding program reads from the PoseBus while the data stream. The GNSS factors fix only
// the sum of the world's heading and the alignment's yaw; while the window estimated both, the
// split drifts and the online world frame turns with it. estimator.hold_alignment_after_m
// (30 m) holds the alignment once it has a baseline; the test checks that it is held and that
// holding it beats never holding it.
TEST(SimLidarInertial, WithGnssTheOnlineEstimateStaysNearTheBatch) {
  std::vector<core::ConfigOverride> o = Overrides();
  o.push_back(core::ParseOverride("backend.final_batch=false"));
  const auto held = test::RunConfig(Configs() + "lidar_inertial_gnss.yaml", Flight(), o);
  const Scores s = Report("LiDAR-inertial + GNSS, online (alignment held after 30 m)", held);
  EXPECT_EQ(held.diagnostics.at("backend").count("alignment_held"), 1u);
  EXPECT_LE(s.ape, 0.35);
  o.push_back(core::ParseOverride("estimator.hold_alignment_after_m=0"));
  const auto free = test::RunConfig(Configs() + "lidar_inertial_gnss.yaml", Flight(), o);
  const Scores f = Report("LiDAR-inertial + GNSS, online (alignment never held)", free);
  EXPECT_LT(s.ape, f.ape);
}

/// The same canal flown from t = 0 without the still start (60 s): a recording that starts in
/// motion, where the IMU's first still-looking window is a cruise (frontends/imu).
const std::string& FlightStartedInMotion() {
  static const std::string dir =
      test::GenerateFlight("sim_canal.yaml", "sim_canal_lidar_moving", [](sim::SimOptions& o) {
        o.duration_s = 60.0;
        o.camera.enabled = false;
        o.trajectory.still_start_s = 0.0;
      });
  return dir;
}

// Only generates this file's flights into the flight cache: ctest runs it first (the
// <executable>_flights fixture, test/CMakeLists.txt), then the tests reading them.
TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  EXPECT_TRUE(std::filesystem::exists(Flight() + "/groundtruth.tum"));
  EXPECT_TRUE(std::filesystem::exists(FlightStartedInMotion() + "/groundtruth.tum"));
}

// The error sits in the first seconds, before the GNSS alignment, while nothing measures the
// speed along the canal. The 2.5 m bound guards against the divergence a held canal axis
// causes when it hands a wrong prediction back tightly (lidar_frontend.degenerate_*).
TEST(SimLidarInertial, WithGnssStartedInMotion) {
  const auto run =
      test::RunConfig(Configs() + "lidar_inertial_gnss.yaml", FlightStartedInMotion(), Overrides());
  const io::TrajectoryTable gt = io::ReadTum(FlightStartedInMotion() + "/groundtruth.tum");
  eval::EvalOptions o;
  o.alignment.mode = eval::AlignmentMode::kSE3;
  const eval::EvalResult ape = eval::Evaluate(gt, io::FromTrajectory(run.trajectory, "est"), o);
  bool warned = false;
  for (const auto& r : run.log->records())
    warned = warned || r.message.find("after motion") != std::string::npos;
  std::printf(
      "sim canal started in motion, LiDAR-inertial + GNSS: APE %.3f m (max %.3f m) over "
      "%zu frames, %.0f m\n",
      ape.stats.rmse, ape.stats.max, ape.stats.count, ape.ref_path_length_m);
  EXPECT_TRUE(warned) << "the IMU should say its still window came after motion";
  EXPECT_LE(ape.stats.rmse, 2.5);
}

// Disabled: configs/lidar_only.yaml on the canal runs away along it (thousands of metres of
// APE; docs/LIDAR_CANAL.md): without an IMU nothing observes the axis. Kept as the target.
TEST(SimLidarInertial, DISABLED_LidarOnlyRuns) {
  const auto run = test::RunConfig(Configs() + "lidar_only.yaml", Flight(), Overrides());
  const Scores s = Report("LiDAR only", run);
  EXPECT_LE(s.ape, 3.0);
}

}  // namespace
}  // namespace fieldslam
