// LidarOdometry (default options) on a fast-turning platform: a simulated forest flight whose
// heading swings by 130 deg every 4 s (up to 102 deg/s), scanned by an OS0-like 64-ring LiDAR
// (90 deg vertical field) at 10 Hz and kept at 2 Hz, as a real Ouster sequence recorded at
// 10 Hz and read every fifth sweep: up to 50 deg of turn between scans, each sweep still 0.1 s
// long (10 deg of turn within it). Every step between kept scans agrees with the ground truth
// within 5 cm, the swing's onset included (the platform leaves rest as the swing starts, the
// prediction from rest 35 deg off). Seeds 1, 2 and 4 were used while tuning; 3 and 5 never.
// A scan from elsewhere, flagged suspect: test/apps/suspect_scan.sh (real KITTI scans).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/se3.hpp"
#include "frontends/lidar/lidar_odometry.hpp"
#include "io/dataset.hpp"
#include "io/trajectory_io.hpp"
#include "sim/sim_options.hpp"
#include "test/support/flight_cache.hpp"

namespace fieldslam::frontends::lidar {
namespace {

constexpr int kKeepEvery = 5;  // 10 Hz sweeps read at 2 Hz
constexpr double kSwingStartS = 1.0;

std::string Flight(int seed) {
  return test::CachedFlight("sim_forest.yaml", [seed](sim::SimOptions& o) {
    o.seed = static_cast<std::uint64_t>(seed);
    o.duration_s = 14.0;
    o.camera.enabled = false;
    o.gnss.enabled = false;
    o.imu.enabled = false;
    o.output.write_point_labels = false;
    o.trajectory.still_start_s = kSwingStartS;
    o.trajectory.yaw_swing_deg = 130.0;
    o.trajectory.yaw_swing_period_s = 4.0;
    o.lidar.rings = 64;
    o.lidar.min_elevation_deg = -45.0;
    o.lidar.max_elevation_deg = 45.0;
    o.lidar.azimuth_step_deg = 0.35;
  });
}

TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  for (int seed : {1, 2, 3, 4, 5}) EXPECT_FALSE(Flight(seed).empty());
}

struct Flown {
  core::SE3 T_body_lidar;
  std::vector<std::shared_ptr<const core::LidarScan>> scans;  // every kKeepEvery-th
  std::map<core::Timestamp, core::SE3> truth;                 // T_world_body
};

Flown Read(int seed) {
  Flown f;
  const std::string dir = Flight(seed);
  const io::DatasetInfo info = io::InspectDataset(dir);
  f.T_body_lidar = info.calibration.BodySensor("lidar0").value();
  io::DatasetOptions o;
  o.imu = o.gnss = o.stereo = false;
  auto source = io::OpenDataset(dir, o);
  int k = 0;
  while (auto m = source->Next()) {
    auto* s = std::get_if<std::shared_ptr<const core::LidarScan>>(&*m);
    if (s != nullptr && k++ % kKeepEvery == 0) f.scans.push_back(*s);
  }
  const io::TrajectoryTable t = io::ReadTum(dir + "/groundtruth.tum");
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Matrix<double, 3, 4>& m = t.poses[i];
    f.truth[t.stamps_ns[i]] = core::SE3(Eigen::Matrix3d(m.leftCols<3>()), m.col(3));
  }
  return f;
}

core::SE3 TruthAt(const Flown& f, core::Timestamp stamp) {
  auto it = f.truth.lower_bound(stamp);
  if (it == f.truth.end()) --it;
  return it->second;
}

class FastTurnSeeds : public ::testing::TestWithParam<int> {};

TEST_P(FastTurnSeeds, EveryStepAgreesWithTheTruth) {
  const Flown f = Read(GetParam());
  ASSERT_GE(f.scans.size(), 25u);
  LidarOdometryOptions options;
  options.registration.stop_on_cycle = true;  // as configs/lidar_only.yaml
  LidarOdometry odometry{options};
  std::vector<core::SE3> poses;
  for (const auto& scan : f.scans) poses.push_back(odometry.RegisterScan(*scan).T_map_scan);
  const core::Timestamp t0 = f.scans.front()->stamp_ns;
  double worst_turn_deg = 0.0;
  for (std::size_t k = 1; k < poses.size(); ++k) {
    const core::SE3 estimated = poses[k - 1].Inverse() * poses[k];
    const core::SE3 truth = f.T_body_lidar.Inverse() *
                            TruthAt(f, f.scans[k - 1]->stamp_ns).Inverse() *
                            TruthAt(f, f.scans[k]->stamp_ns) * f.T_body_lidar;
    const double error = (truth.Inverse() * estimated).translation.norm();
    const double turn_deg = core::LogSO3(truth.rotation).norm() * 180.0 / M_PI;
    worst_turn_deg = std::max(worst_turn_deg, turn_deg);
    const double start_s = core::ToSeconds(f.scans[k - 1]->stamp_ns - t0);
    EXPECT_LT(error, 0.05) << "step " << k << " at " << start_s << " s, true turn " << turn_deg
                           << " deg";
  }
  EXPECT_GT(worst_turn_deg, 45.0) << "the flight is not the fast-turning one";
}

INSTANTIATE_TEST_SUITE_P(Seeds, FastTurnSeeds, ::testing::Values(1, 2, 3, 4, 5));

}  // namespace
}  // namespace fieldslam::frontends::lidar
