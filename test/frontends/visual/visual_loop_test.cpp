// Visual loop closure by place recognition (frontends/visual/visual_loop_closure.hpp) on real
// stereo through the estimator. The shared KITTI 06 excerpt (frames 0-50, about 60 m of road)
// never comes back to a place, so the test drives it there and back: the even frames out, the
// odd frames back (the car reversing over its own path; every image of the return is one the
// outbound leg never saw, taken about 1.2 m from the nearest outbound one). The run with loop
// closure must find closures by place recognition, hand them through the consistency guard,
// pair only keyframes truly at one place (ground truth), and leave the APE no worse than the
// same run without them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "eval/evaluate.hpp"
#include "frontends/visual/visual_loop_closure.hpp"
#include "io/trajectory_io.hpp"
#include "test/backends/run_support.hpp"
#include "test/frontends/visual/visual_test_support.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam {
namespace {

namespace fs = std::filesystem;

constexpr double kFramePeriodS = 0.1036;  // KITTI's camera period (the excerpt has no times.txt)

/// The source frames of the replay, in order: even frames 0-50, frame 50 again (the stop before
/// reversing, so the constant-velocity prediction is never 3.6 m off), odd frames 49-1.
std::vector<int> ThereAndBack() {
  std::vector<int> frames;
  for (int i = 0; i <= 50; i += 2) frames.push_back(i);
  frames.push_back(50);
  for (int i = 49; i >= 1; i -= 2) frames.push_back(i);
  return frames;
}

/// A KITTI sequence folder <root>/sequences/06 replaying `frames` of the shared excerpt (images
/// linked, not copied), with times.txt and the matching ground truth in <root>/poses/06.txt.
std::string WriteReplay(const std::vector<int>& frames) {
  const fs::path src = test::SharedDataPath("kitti06_stereo");
  const fs::path root =
      fs::temp_directory_path() / ("fieldslam_visual_loop_" + std::to_string(::getpid()));
  fs::remove_all(root);
  test::RemoveAtExit(root.string());
  const fs::path seq = root / "sequences" / "06";
  fs::create_directories(seq / "image_0");
  fs::create_directories(seq / "image_1");
  fs::create_directories(root / "poses");
  fs::copy_file(src / "sequences/06/calib.txt", seq / "calib.txt");
  std::vector<std::string> gt_lines;
  {
    std::ifstream in(src / "poses/06.txt");
    for (std::string line; std::getline(in, line);) gt_lines.push_back(line);
  }
  std::ofstream times(seq / "times.txt"), poses(root / "poses" / "06.txt");
  char name[32];
  for (std::size_t k = 0; k < frames.size(); ++k) {
    std::snprintf(name, sizeof(name), "%06d.png", frames[k]);
    const std::string from = name;
    std::snprintf(name, sizeof(name), "%06zu.png", k);
    fs::create_symlink(src / "sequences/06/image_0" / from, seq / "image_0" / name);
    fs::create_symlink(src / "sequences/06/image_1" / from, seq / "image_1" / name);
    times << static_cast<double>(k) * kFramePeriodS << "\n";
    poses << gt_lines.at(static_cast<std::size_t>(frames[k])) << "\n";
  }
  return root.string();
}

/// The place database is trained from the first 20 keyframes (of 51) and candidates are 10
/// keyframes old: the shipped 50 and 30 are for runs of thousands of keyframes.
std::vector<core::ConfigOverride> LoopOn() {
  return {{"visual_frontend.loop_closure.enabled", "true"},
          {"visual_frontend.loop_closure.place.train_after_keyframes", "20"},
          {"visual_frontend.loop_closure.place.min_age_keyframes", "10"}};
}

double Ape(const std::string& root, const core::Trajectory& trajectory) {
  eval::EvalOptions o;
  o.association.by_index = true;
  o.alignment.mode = eval::AlignmentMode::kSE3;
  return eval::Evaluate(io::ReadKitti(root + "/poses/06.txt"), io::FromTrajectory(trajectory, "e"),
                        o)
      .stats.rmse;
}

/// The stamps (s) of the keyframes of every closure handed to the graph, from its log line.
std::vector<std::pair<double, double>> HandedClosures(const test::ConfigRun& run) {
  std::vector<std::pair<double, double>> out;
  for (const auto& r : run.log->records()) {
    double t_to = 0.0, t_from = 0.0;
    if (std::sscanf(r.message.c_str(),
                    "visual: loop closure of the keyframe at t=%lf s with the one at t=%lf s",
                    &t_to, &t_from) != 2)
      continue;
    EXPECT_EQ(r.level, core::LogLevel::kInfo);
    out.emplace_back(t_to, t_from);
  }
  return out;
}

/// Wall time of the visual frontend over the run: its calls of `kind` ("stereo": the frames,
/// "keyframe": OnKeyframe, where loop closure runs), ms.
double VisualMs(const test::ConfigRun& run, const std::string& kind) {
  const auto it = run.timing.find("visual");
  if (it == run.timing.end()) return 0.0;
  const auto t = it->second.find(kind);
  return t == it->second.end() ? 0.0 : t->second.total_ms;
}

double Count(const test::ConfigRun& run, const std::string& name) {
  const auto it = run.diagnostics.find("visual");
  if (it == run.diagnostics.end()) return 0.0;
  const auto c = it->second.find(name);
  return c == it->second.end() ? 0.0 : c->second;
}

TEST(VisualLoop, KittiThereAndBackClosesTrueLoopsAndKeepsTheApe) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/poses/06.txt");
  const std::vector<int> frames = ThereAndBack();
  const std::string root = WriteReplay(frames);
  const std::string config = test::Configs() + "kitti_stereo.yaml";
  const io::TrajectoryTable gt = io::ReadKitti(root + "/poses/06.txt");
  ASSERT_EQ(gt.poses.size(), frames.size());

  const auto off =
      test::RunConfig(config, root, {{"visual_frontend.loop_closure.enabled", "false"}});
  const auto on = test::RunConfig(config, root, LoopOn());
  ASSERT_EQ(off.trajectory.size(), frames.size());
  ASSERT_EQ(on.trajectory.size(), frames.size());

  // Every closure handed to the graph; both keyframes from the ground truth.
  int closures = 0;
  double worst_m = 0.0;
  for (const auto& [t_to, t_from] : HandedClosures(on)) {
    const auto to = static_cast<std::size_t>(std::lround(t_to / kFramePeriodS));
    const auto from = static_cast<std::size_t>(std::lround(t_from / kFramePeriodS));
    ASSERT_LT(to, frames.size());
    ASSERT_LT(from, to);
    const double apart_m = (gt.poses[to].col(3) - gt.poses[from].col(3)).norm();
    worst_m = std::max(worst_m, apart_m);
    std::printf("  closure: replay frame %zu (KITTI %d) with %zu (KITTI %d), %.2f m apart\n", to,
                frames[to], from, frames[from], apart_m);
    EXPECT_LT(apart_m, 5.0) << "a closure pairs keyframes that are not at one place";
    ++closures;
  }
  const double ape_off = Ape(root, off.trajectory), ape_on = Ape(root, on.trajectory);
  std::printf(
      "KITTI 06 there and back (%zu frames, even out, odd back), stereo only: APE %.3f m "
      "without loop closure, %.3f m with; %d closures (%.0f verified by PnP, %.0f to the guard, "
      "%.0f handed), farthest apart %.2f m; the visual frontend's time over the run without / "
      "with: frames %.0f / %.0f ms, keyframes %.0f / %.0f ms\n",
      frames.size(), ape_off, ape_on, closures, Count(on, "loop_place_verified"),
      Count(on, "loop_place_candidates"), Count(on, "loop_place_closures"), worst_m,
      VisualMs(off, "stereo"), VisualMs(on, "stereo"), VisualMs(off, "keyframe"),
      VisualMs(on, "keyframe"));
  EXPECT_GE(closures, 5);
  EXPECT_EQ(closures, static_cast<int>(Count(on, "loop_place_closures")));
  EXPECT_EQ(Count(off, "loop_place_closures"), 0.0);
  EXPECT_LE(ape_on, ape_off + 0.005) << "loop closure made the estimate worse";
}

core::SE3 ToSE3(const io::Pose34& P) {
  const Eigen::Matrix3d R = P.leftCols<3>();
  return core::SE3(Eigen::Quaterniond(R).normalized(), P.col(3));
}

// The closer alone, without any estimate (PnP from the RANSAC pose only), every frame of the
// replay a keyframe: each accepted closure's relative pose against the ground truth's.
TEST(VisualLoop, KittiThereAndBackClosuresMatchTheGroundTruth) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/poses/06.txt");
  const std::vector<int> frames = ThereAndBack();
  const std::string root = WriteReplay(frames);
  const auto sequence = frontends::visual::test::LoadKitti(root, "06");
  ASSERT_EQ(sequence.frames.size(), frames.size());
  const io::TrajectoryTable gt = io::ReadKitti(root + "/poses/06.txt");
  const frontends::visual::VisualOdometryOptions vo;
  frontends::visual::StereoOdometry odometry(sequence.calibration, vo);
  odometry.KeepStereoFeatures(true);
  frontends::visual::VisualLoopClosureOptions options;
  options.enabled = true;
  options.place.train_after_keyframes = 20;
  options.place.min_age_keyframes = 10;
  frontends::visual::VisualLoopCloser closer(options, odometry.camera(),
                                             odometry.T_left_rectified(), vo.tracking, 0.5);
  std::vector<core::Timestamp> stamps;
  const auto no_estimate = [](core::Timestamp) { return std::optional<core::SE3>(); };
  int accepted = 0;
  double worst_m = 0.0, worst_deg = 0.0;
  std::vector<double> chi2;
  for (std::size_t k = 0; k < sequence.frames.size(); ++k) {
    stamps.push_back(sequence.frames[k].stamp_ns);
    frontends::visual::VisualOdometryResult r = odometry.Track(sequence.frames[k]);
    if (k > 0 && frames[k] == frames[k - 1]) continue;  // the stop: the same image again
    const auto a = closer.AddKeyframe(r.stamp_ns, std::move(r.features), no_estimate);
    if (!a.accepted) continue;
    const auto from = static_cast<std::size_t>(
        std::find(stamps.begin(), stamps.end(), a.constraint.from_ns) - stamps.begin());
    ASSERT_LT(from, k);
    const core::SE3 truth = ToSE3(gt.poses[from]).Inverse() * ToSE3(gt.poses[k]);
    const core::SE3 error = truth.Inverse() * a.constraint.T_from_to;
    const double e_m = error.translation.norm();
    const double e_deg = core::AngleOf(error.rotation) * 180.0 / M_PI;
    core::Vector6d xi;
    xi << truth.rotation.inverse() * (a.constraint.T_from_to.translation - truth.translation),
        core::LogSO3(error.rotation);
    chi2.push_back(xi.dot(a.constraint.information * xi));
    std::printf(
        "  KITTI %2d with %2d: %3d matches, %3d inliers, score %.3f; error %.3f m, %.3f deg, "
        "chi2 %.1f\n",
        frames[k], frames[from], a.matches, a.inliers, a.score, e_m, e_deg, chi2.back());
    worst_m = std::max(worst_m, e_m);
    worst_deg = std::max(worst_deg, e_deg);
    ++accepted;
  }
  std::sort(chi2.begin(), chi2.end());
  std::printf(
      "KITTI 06 there and back, every frame a keyframe, no estimate: %d closures, relative pose "
      "error at most %.3f m and %.3f deg, median chi2 %.1f (6 dof)\n",
      accepted, worst_m, worst_deg, chi2.empty() ? 0.0 : chi2[chi2.size() / 2]);
  EXPECT_GE(accepted, 10);
  EXPECT_LT(worst_m, 0.15);
  EXPECT_LT(worst_deg, 0.5);
}

// ---------------------------------------------------------------------------------------------
// A simulated canal flight (configs/sim_canal_small.yaml for 15 s, stereo + IMU, no GNSS: the
// flight of test/backends/sim_stereo_imu_test.cpp) goes out and comes back along the other bank
// with the camera looking the other way, so it sees few of its views again; its textures are
// generated, so look-alike places are likely. Closures may be few or none, but each one handed
// must pair keyframes truly near each other, and the APE must not get worse.

const std::string& CanalFlight() {
  static const std::string dir = test::GenerateFlight(
      "sim_canal_small.yaml", "sim_canal_stereo_flight", [](sim::SimOptions& o) {
        o.duration_s = 15.0;
        o.lidar.enabled = false;
      });
  return dir;
}

// Only generates this file's flight into the flight cache (the <executable>_flights fixture).
TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  EXPECT_TRUE(fs::exists(CanalFlight() + "/groundtruth.tum"));
}

TEST(VisualLoopSim, CanalOutAndBackHandsOnlyTrueClosures) {
  const std::string config = test::Configs() + "sim_stereo_imu.yaml";
  const std::string& dir = CanalFlight();
  const auto off =
      test::RunConfig(config, dir, {{"visual_frontend.loop_closure.enabled", "false"}});
  const auto on = test::RunConfig(config, dir, {{"visual_frontend.loop_closure.enabled", "true"}});
  const io::TrajectoryTable gt = io::ReadTum(dir + "/groundtruth.tum");
  ASSERT_TRUE(gt.has_stamps());
  const auto nearest = [&gt](double t_s) {
    const auto it = std::lower_bound(gt.stamps_s.begin(), gt.stamps_s.end(), t_s);
    std::size_t i = static_cast<std::size_t>(it - gt.stamps_s.begin());
    if (i == gt.size() || (i > 0 && t_s - gt.stamps_s[i - 1] < gt.stamps_s[i] - t_s)) --i;
    return gt.position(i);
  };
  double worst_m = 0.0;
  const auto handed = HandedClosures(on);
  for (const auto& [t_to, t_from] : handed) {
    const double apart_m = (nearest(t_to) - nearest(t_from)).norm();
    worst_m = std::max(worst_m, apart_m);
    EXPECT_LT(apart_m, 5.0) << "a closure at t=" << t_to << " s pairs keyframes not at one place";
  }
  const double ape_off = test::ScoreAgainstGroundTruth(dir, off.trajectory, {10.0}).ape.stats.rmse;
  const double ape_on = test::ScoreAgainstGroundTruth(dir, on.trajectory, {10.0}).ape.stats.rmse;
  std::printf(
      "sim canal 15 s out and back, stereo + IMU: APE %.3f m without loop closure, %.3f m with; "
      "%zu closures handed (%.0f verified by PnP, %.0f to the guard, %.0f implausible), farthest "
      "apart %.2f m\n",
      ape_off, ape_on, handed.size(), Count(on, "loop_place_verified"),
      Count(on, "loop_place_candidates"), Count(on, "loop_place_implausible"), worst_m);
  EXPECT_LE(ape_on, ape_off + 0.005) << "loop closure made the estimate worse";
}

}  // namespace
}  // namespace fieldslam
