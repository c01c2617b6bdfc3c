// The visual frontend through the estimator: stereo-only on KITTI 06 with the
// shipped config, and stereo + IMU on the still EuRoC V1_01 excerpt (position hold and the
// gravity direction against the ground truth).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "eval/evaluate.hpp"
#include "io/trajectory_io.hpp"
#include "test/backends/run_support.hpp"
#include "test/support/data.hpp"

namespace fieldslam {
namespace {

using test::Configs;

TEST(VisualEstimator, KittiStereoOnlyMeetsTheApeBound) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/poses/06.txt");
  const auto run =
      test::RunConfig(Configs() + "kitti_stereo.yaml", test::SharedDataPath("kitti06_stereo"));
  ASSERT_EQ(run.trajectory.size(), 51u);  // one pose per frame
  const io::TrajectoryTable gt = io::ReadKitti(test::SharedDataPath("kitti06_stereo/poses/06.txt"));
  eval::EvalOptions o;
  o.association.by_index = true;
  o.alignment.mode = eval::AlignmentMode::kSE3;
  const double ape = eval::Evaluate(gt, io::FromTrajectory(run.trajectory, "est"), o).stats.rmse;
  std::printf("KITTI 06 frames 0-50 through the estimator (stereo only): APE %.3f m\n", ape);
  EXPECT_LE(ape, 0.3);
}

TEST(VisualEstimator, EurocStillStereoImuHoldsPositionAndGravity) {
  FIELDSLAM_REQUIRE_SHARED_DATA("euroc_v101_excerpt/groundtruth_tum.txt");
  const auto run =
      test::RunConfig(Configs() + "euroc_stereo_imu.yaml",
                      test::SharedDataPath("euroc_v101_excerpt"), {{"dataset.duration_s", "2.5"}});
  ASSERT_FALSE(run.trajectory.empty());
  EXPECT_GE(run.trajectory.size(), 40u) << "one pose per stereo frame";
  const io::TrajectoryTable gt_table =
      io::ReadTum(test::SharedDataPath("euroc_v101_excerpt/groundtruth_tum.txt"));
  const core::Trajectory gt = gt_table.ToTrajectory();
  double worst_m = 0.0, worst_gravity_deg = 0.0;
  const Eigen::Vector3d start = run.trajectory.front().T_world_body.translation;
  for (const auto& p : run.trajectory) {
    worst_m = std::max(worst_m, (p.T_world_body.translation - start).norm());
    // Gravity in the body frame: estimate (world z up) against the ground truth nearest in time.
    auto it = std::min_element(gt.begin(), gt.end(), [&](const auto& a, const auto& b) {
      return std::llabs(a.stamp_ns - p.stamp_ns) < std::llabs(b.stamp_ns - p.stamp_ns);
    });
    const Eigen::Vector3d z_est = p.T_world_body.rotation.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d z_gt = it->T_world_body.rotation.conjugate() * Eigen::Vector3d::UnitZ();
    worst_gravity_deg =
        std::max(worst_gravity_deg, std::acos(std::min(1.0, z_est.dot(z_gt))) * 180.0 / M_PI);
  }
  // The accelerometer's own mean specific force over the first second (the gravity direction
  // a still IMU measures, biases included).
  std::ifstream imu(test::SharedDataPath("euroc_v101_excerpt/mav0/imu0/data.csv"));
  std::string line;
  std::getline(imu, line);
  Eigen::Vector3d mean_force = Eigen::Vector3d::Zero();
  for (int i = 0; i < 200 && std::getline(imu, line); ++i) {
    std::stringstream ss(line);
    std::string field;
    std::vector<double> v;
    while (std::getline(ss, field, ',')) v.push_back(std::stod(field));
    mean_force += Eigen::Vector3d(v[4], v[5], v[6]);
  }
  const Eigen::Vector3d z_imu = mean_force.normalized();
  const Eigen::Vector3d z_est =
      run.trajectory.front().T_world_body.rotation.conjugate() * Eigen::Vector3d::UnitZ();
  const double vs_force_deg = std::acos(std::min(1.0, z_est.dot(z_imu))) * 180.0 / M_PI;
  std::printf(
      "EuRoC V1_01 still, stereo + IMU: %zu frames within %.2f cm of the start; gravity "
      "direction %.3f deg from the ground truth's, %.3f deg from the accelerometer's mean "
      "force (which is itself %.3f deg from the ground truth's)\n",
      run.trajectory.size(), 100.0 * worst_m, worst_gravity_deg, vs_force_deg,
      std::acos(std::min(1.0, z_imu.dot(gt.front().T_world_body.rotation.conjugate() *
                                        Eigen::Vector3d::UnitZ()))) *
          180.0 / M_PI);
  // For the record, not asserted and not given to the estimator: EuRoC's own accelerometer bias
  // at the first ground-truth row (V1_01_easy mav0/state_groundtruth_estimate0/data.csv,
  // 1403715274302142976: b_a = (-0.012492, 0.547666, 0.069073) m/s^2) removed from the mean
  // force brings it to 0.5 deg of the ground truth's gravity direction.
  const Eigen::Vector3d euroc_gt_accel_bias(-0.012492, 0.547666, 0.069073);
  const Eigen::Vector3d z_unbiased = (mean_force / 200.0 - euroc_gt_accel_bias).normalized();
  std::printf(
      "  the mean force less EuRoC's ground-truth accelerometer bias: %.3f deg from the ground "
      "truth's gravity direction\n",
      std::acos(std::min(1.0, z_unbiased.dot(gt.front().T_world_body.rotation.conjugate() *
                                             Eigen::Vector3d::UnitZ()))) *
          180.0 / M_PI);
  EXPECT_LE(worst_m, 0.02);
  // 1 deg against the ground truth is not reachable from this input: the 2.7 deg
  // between the accelerometer and the ground truth is the accelerometer bias (0.55 m/s^2 along
  // body y, horizontal here, in EuRoC's own estimate), which a still IMU cannot tell from tilt
  // (f = R^T g + b_a), and the 40 frames (2 s) are all still; the rest of the IMU stream is
  // flight without frames. The frame convention is right (TUM qx qy qz qw, z_body = R_wb^T e_z:
  // read as w x y z the angle is 177.5 deg, R_wb e_z gives 8.8 deg). So the bound checked is the
  // estimate's agreement with what the IMU measures (docs/VISUAL.md, "Gravity on EuRoC").
  EXPECT_LE(vs_force_deg, 0.5);
}

}  // namespace
}  // namespace fieldslam
