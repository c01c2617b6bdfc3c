// Localization-only mode on a simulated canal (docs/LOCALIZATION.md): the flight mapped with
// GNSS (configs/lidar_inertial_gnss.yaml), then recorded again with other sensor noise and
// localized on the saved map without GNSS (configs/lidar_inertial.yaml, estimator.mode
// localize), the LiDAR cut for 5 s midway. Per replay seed: the APE in the map's frame, the
// map's size, and how soon after the LiDAR returns the online state is back on the map.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "api/system.hpp"
#include "eval/evaluate.hpp"
#include "io/file_bytes.hpp"
#include "io/trajectory_io.hpp"
#include "sim/sim_options.hpp"
#include "test/backends/run_support.hpp"

namespace fieldslam {
namespace {

constexpr double kDurationS = 60.0;
constexpr double kLossStartS = 30.0;  // after the start of the recording
constexpr double kLossS = 5.0;

std::string Flight(long long noise_seed) {
  return test::GenerateFlight("sim_canal.yaml", "localize_canal_" + std::to_string(noise_seed),
                              [noise_seed](sim::SimOptions& o) {
                                o.duration_s = kDurationS;
                                o.camera.enabled = false;
                                o.noise_seed = noise_seed;
                              });
}

std::vector<core::Measurement> Stream(const std::string& flight, const std::string& config) {
  api::Recording recording(flight, config);
  std::vector<core::Measurement> out;
  while (auto m = recording.Next()) out.push_back(*m);
  return out;
}

api::SystemOptions Options(const std::string& flight, const std::string& config,
                           std::vector<std::string> overrides) {
  api::SystemOptions o;
  o.config = config;
  o.calibration = api::Recording(flight, config).calibration();
  o.overrides = std::move(overrides);
  return o;
}

// Ground truth at a stamp (linear in position), m.
Eigen::Vector3d TruthAt(const io::TrajectoryTable& gt, core::Timestamp t) {
  const auto hi = std::lower_bound(gt.stamps_ns.begin(), gt.stamps_ns.end(), t);
  if (hi == gt.stamps_ns.begin()) return gt.position(0);
  if (hi == gt.stamps_ns.end()) return gt.position(gt.size() - 1);
  const std::size_t j = static_cast<std::size_t>(hi - gt.stamps_ns.begin());
  const double s = static_cast<double>(t - gt.stamps_ns[j - 1]) /
                   static_cast<double>(gt.stamps_ns[j] - gt.stamps_ns[j - 1]);
  return (1.0 - s) * gt.position(j - 1) + s * gt.position(j);
}

struct Map {
  std::string path;
  eval::Alignment truth_from_map;  // the map's world in the simulator's
};

const Map& SavedMap() {
  static const Map map = [] {
    const std::string flight = Flight(1);
    const std::string config = test::Configs() + "lidar_inertial_gnss.yaml";
    api::System mapping(Options(flight, config, {}));
    for (const auto& m : Stream(flight, config)) mapping.Push(m);
    mapping.Finish();
    Map out;
    // Per process: ctest runs this file's cases side by side, each with its own map.
    out.path = ::testing::TempDir() + "/localize_canal_" + std::to_string(::getpid()) + ".fsmap";
    mapping.SaveMap(out.path);
    eval::EvalOptions o;
    o.alignment.mode = eval::AlignmentMode::kSE3;
    const io::TrajectoryTable gt = io::ReadTum(flight + "/groundtruth.tum");
    out.truth_from_map =
        eval::AssociateAndAlign(gt, io::FromTrajectory(mapping.Trajectory(), "map"), o).alignment;
    const double ape =
        eval::Evaluate(gt, io::FromTrajectory(mapping.Trajectory(), "map"), o).stats.rmse;
    std::printf("canal map: %s, mapping APE %.3f m\n", out.path.c_str(), ape);
    return out;
  }();
  return map;
}

struct Replay {
  double ape_m = 0.0;          // final trajectory, in the map's frame (no new alignment)
  double online_rmse_m = 0.0;  // Latest() at every 10th IMU sample
  std::map<core::Timestamp, double> online_error_m;  // by stamp
  bool lost_after_return = false;                    // kLost from 2 s after the LiDAR's return
  double map_points_first = 0.0, map_points_last = 0.0;
  bool map_unchanged = false;
  std::string start;  // the log's line on how the start was found
};

// The replay of `noise_seed` on the map, with the LiDAR cut for kLossS when `loss`.
Replay Localize(long long noise_seed, bool loss, bool start_from_gnss) {
  const Map& map = SavedMap();
  const std::string flight = Flight(noise_seed);
  const std::string config = test::Configs() + "lidar_inertial.yaml";
  api::SystemOptions options =
      Options(flight, config, {"estimator.mode=localize", "estimator.map=" + map.path});
  auto log = std::make_shared<core::MemoryLogger>();
  options.logger = log;
  api::System system(options);
  const io::TrajectoryTable gt = io::ReadTum(flight + "/groundtruth.tum");
  const auto in_truth = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(map.truth_from_map.rotation * p + map.truth_from_map.translation);
  };
  // With the GNSS start the fixes are read too (the same dataset section but gnss).
  const auto stream =
      Stream(flight, start_from_gnss ? test::Configs() + "lidar_inertial_gnss.yaml" : config);
  const core::Timestamp t0 = core::StampOf(stream.front());
  const core::Timestamp loss_begin = t0 + core::FromSeconds(kLossStartS);
  const core::Timestamp loss_end = loss_begin + core::FromSeconds(kLossS);
  Replay r;
  double sum2 = 0.0;
  std::size_t imu = 0;
  bool started = false, fixed = false;
  for (const auto& m : stream) {
    // No GNSS; with `start_from_gnss` its fixes until the start is found in the map.
    if (std::holds_alternative<core::GnssFix>(m) && (!start_from_gnss || started)) continue;
    const core::Timestamp t = core::StampOf(m);
    const bool scan = std::holds_alternative<std::shared_ptr<const core::LidarScan>>(m);
    if (loss && scan && t >= loss_begin && t < loss_end) continue;  // the LiDAR lost
    if (start_from_gnss && scan && !fixed) continue;                // a fix before the first scan
    if (std::holds_alternative<core::GnssFix>(m)) fixed = true;
    system.Push(m);
    if (!std::holds_alternative<core::ImuSample>(m) || ++imu % 10 != 0) continue;
    const api::LatestState s = system.Latest();
    if (s.status == api::TrackingStatus::kInitializing) continue;
    started = true;
    if (s.localization && r.map_points_first == 0.0)
      r.map_points_first = s.localization->map_points;
    if (s.localization) r.map_points_last = s.localization->map_points;
    const double e = (in_truth(s.state.T_world_body.translation) - TruthAt(gt, t)).norm();
    r.online_error_m[t] = e;
    sum2 += e * e;
    if (t >= loss_end + core::FromSeconds(2.0) && s.status == api::TrackingStatus::kLost)
      r.lost_after_return = true;
  }
  system.Finish();
  for (const auto& record : log->records()) {
    if (record.message.find("found in the map") != std::string::npos) r.start = record.message;
  }
  r.online_rmse_m =
      std::sqrt(sum2 / static_cast<double>(std::max<std::size_t>(1, r.online_error_m.size())));
  double final2 = 0.0;
  const core::Trajectory trajectory = system.Trajectory();
  for (const auto& p : trajectory)
    final2 += (in_truth(p.T_world_body.translation) - TruthAt(gt, p.stamp_ns)).squaredNorm();
  r.ape_m = trajectory.empty() ? 1e9 : std::sqrt(final2 / static_cast<double>(trajectory.size()));
  const std::string after =
      ::testing::TempDir() + "/localize_canal_after_" + std::to_string(::getpid()) + ".fsmap";
  system.SaveMap(after);
  r.map_unchanged = io::ReadFileBytes(after) == io::ReadFileBytes(map.path);
  return r;
}

// Seed 2 was used while choosing the localization's options; seed 3 never was. Both start by
// the global search over the map's keyframes.
class LocalizeCanal : public ::testing::TestWithParam<long long> {};

TEST_P(LocalizeCanal, StaysOnTheSavedMapWithoutGnssAndRecoversAfterAFiveSecondLidarLoss) {
  const Replay cut = Localize(GetParam(), true, false);
  const Replay whole = Localize(GetParam(), false, false);
  EXPECT_NE(cut.start.find("from the global search"), std::string::npos) << cut.start;
  // Recovery: how far the run with the outage is behind the one without, from the LiDAR's
  // return on. Along a featureless stretch of the canal neither run sees the canal's axis (the
  // map constrains it only where banks and bushes vary): both then drift alike.
  const core::Timestamp loss_end =
      cut.online_error_m.begin()->first + core::FromSeconds(kLossStartS + kLossS);
  double at_return = 0.0, worst_after_2s = 0.0;
  core::Timestamp first = 0;
  for (const auto& [t, e] : cut.online_error_m) {
    if (t < loss_end) continue;
    const auto w = whole.online_error_m.find(t);
    if (w == whole.online_error_m.end()) continue;
    const double excess = e - w->second;
    if (first == 0) {
      first = t;
      at_return = excess;
    }
    if (t >= loss_end + core::FromSeconds(2.0)) worst_after_2s = std::max(worst_after_2s, excess);
  }
  std::printf(
      "canal replay noise seed %lld on the map without GNSS: APE %.3f m (online %.3f m); with "
      "the LiDAR cut %.0f-%.0f s: APE %.3f m (online %.3f m), %.3f m more error than without "
      "the cut at the LiDAR's return, at most %.3f m more from 2 s after; map points %.0f -> "
      "%.0f\n",
      GetParam(), whole.ape_m, whole.online_rmse_m, kLossStartS, kLossStartS + kLossS, cut.ape_m,
      cut.online_rmse_m, at_return, worst_after_2s, cut.map_points_first, cut.map_points_last);
  EXPECT_LE(whole.ape_m, 0.2);
  EXPECT_LE(cut.ape_m, 0.2);
  // Online (Latest at IMU rate, before the smoothing of later keyframes): a sanity bound.
  EXPECT_LE(whole.online_rmse_m, 0.4);
  EXPECT_LE(cut.online_rmse_m, 0.4);
  EXPECT_LE(worst_after_2s, 0.1);
  EXPECT_FALSE(cut.lost_after_return);
  EXPECT_GT(cut.map_points_first, 0.0);
  EXPECT_EQ(cut.map_points_first, cut.map_points_last);
  EXPECT_TRUE(cut.map_unchanged);
}

INSTANTIATE_TEST_SUITE_P(NoiseSeeds, LocalizeCanal, ::testing::Values(2LL, 3LL));

// Started from the first GNSS fix (the fixes end there; noise seed 4, never used while
// tuning): on a canal the fix's error along the axis stays until banks or bushes vary.
TEST(LocalizeCanalFromGnss, StartsAtTheFirstFixAndStaysOnTheMap) {
  const Replay r = Localize(4, false, true);
  std::printf(
      "canal replay noise seed 4 started from the first GNSS fix: APE %.3f m (online %.3f m)\n",
      r.ape_m, r.online_rmse_m);
  EXPECT_NE(r.start.find("from the GNSS fix"), std::string::npos) << r.start;
  EXPECT_LE(r.ape_m, 0.2);
  EXPECT_LE(r.online_rmse_m, 0.5);
  EXPECT_TRUE(r.map_unchanged);
}

}  // namespace
}  // namespace fieldslam
