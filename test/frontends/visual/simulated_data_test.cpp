// The visual frontend on the simulator's canal flight (moving, with exact ground truth): the
// pinhole pair is read back through io/ like any EuRoC dataset and rectified (identity maps).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "io/euroc_source.hpp"
#include "io/trajectory_io.hpp"
#include "sim/dataset.hpp"
#include "test/frontends/visual/visual_test_support.hpp"
#include "test/support/data.hpp"
#include "test/support/flight_cache.hpp"

namespace fieldslam::frontends::visual {
namespace {

/// 4 s over a 120 m canal (the simulator's defaults otherwise), camera at 10 Hz, no LiDAR.
std::string Flight() {
  sim::SimOptions o;
  o.duration_s = 4.0;
  o.canal.length_m = 120.0;
  o.camera.rate_hz = 10.0;
  o.camera.write_labels = false;
  o.lidar.enabled = false;
  return fieldslam::test::CachedFlight(o, "visual_sim_canal");
}

// Only generates this file's flight into the flight cache: ctest runs it first (the
// <executable>_flights fixture, test/CMakeLists.txt), then the test reading it.
TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  EXPECT_TRUE(std::filesystem::exists(Flight() + "/groundtruth.tum"));
}

TEST(SimulatedData, CanalFlightStereoOdometry) {
  const std::string dir = Flight();
  const auto sequence = test::LoadEuroc(dir);
  ASSERT_GE(sequence.frames.size(), 30u);
  const auto layout = io::FindEurocLayout(dir);
  const auto rig = io::ReadEurocCalibration(layout);
  const core::SE3 T_body_cam = rig.BodySensor("cam0").value();
  const auto truth = io::ReadEuroc(layout.ground_truth_csv);
  ASSERT_FALSE(truth.stamps_ns.empty());

  const auto results = test::Run(sequence);
  std::vector<io::Pose34> reference, estimate;
  core::SE3 T_world_cam_first;
  std::size_t j = 0;
  int ok = 0;
  for (const auto& r : results) {
    while (j + 1 < truth.size() && truth.stamps_ns[j + 1] <= r.stamp_ns) ++j;
    ASSERT_LE(std::abs(truth.stamps_ns[j] - r.stamp_ns), 1'000'000) << "no truth at the frame";
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topRows<3>() = truth.poses[j];
    const core::SE3 T_world_cam = core::SE3::FromMatrix(T) * T_body_cam;
    if (reference.empty()) T_world_cam_first = T_world_cam;
    reference.push_back((T_world_cam_first.Inverse() * T_world_cam).Matrix3x4());
    estimate.push_back(r.T_world_camera.Matrix3x4());
    ok += r.status == TrackingStatus::kOk ? 1 : 0;
  }
  const auto score = test::Score(reference, estimate);
  std::printf(
      "simulated canal, %zu frames (%.1f m): APE %.3f m RMSE, RPE median %.2f cm (max "
      "%.2f cm), rotation median %.3f deg, %d frames tracked\n",
      results.size(), score.path_length_m, score.ape_rmse_m, 100.0 * score.rpe_median_m,
      100.0 * score.rpe_max_m, score.rpe_rot_median_deg, ok);
  EXPECT_EQ(ok, static_cast<int>(results.size()) - 1);
  EXPECT_LE(score.ape_rmse_m, 0.02 * score.path_length_m);
}

}  // namespace
}  // namespace fieldslam::frontends::visual
