#include "frontends/lidar/lidar_odometry.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <string>

#include "test/frontends/lidar/lidar_test_support.hpp"

namespace fieldslam::frontends::lidar {
namespace {

using testing::Pose;
using testing::RotationErrorDeg;
using testing::SimulateScan;
using testing::TranslationError;

constexpr std::int64_t kTenHz = 100'000'000;

TEST(LidarOdometry, TracksAMovingSensorWithDeskew) {
  const testing::Scene scene = testing::Courtyard();
  core::Vector6d twist;
  twist << 3.0, 0.0, 0.0, 0.0, 0.0, 0.2;  // 3 m/s, 0.2 rad/s, during the sweeps as well.
  auto logger = std::make_shared<core::MemoryLogger>();
  LidarOdometry odometry(LidarOdometryOptions{}, logger);
  const core::SE3 T_world_0 = Pose(-10, 0, 0);
  // The sensor starts at rest (scan 0 is not skewed) and jumps to the twist: constant velocity
  // lags on scan 1, re-deskewing catches up.
  for (int k = 0; k < 15; ++k) {
    const core::SE3 T_world_k = T_world_0 * core::ExpSE3(twist * (0.1 * k));
    const OdometryResult r = odometry.RegisterScan(
        SimulateScan(scene, T_world_k, {}, k * kTenHz, k == 0 ? nullptr : &twist));
    const core::SE3 truth = T_world_0.Inverse() * T_world_k;
    std::cout << "scan " << k << ": " << TranslationError(r.T_map_scan, truth) << " m, "
              << RotationErrorDeg(r.T_map_scan, truth) << " deg\n";
    EXPECT_LT(TranslationError(r.T_map_scan, truth), k == 1 ? 0.15 : 0.04) << "scan " << k;
    EXPECT_LT(RotationErrorDeg(r.T_map_scan, truth), k == 1 ? 0.5 : 0.25) << "scan " << k;
    EXPECT_EQ(r.status, k == 0 ? ScanStatus::kFirst : ScanStatus::kTracked) << r.note;
    if (k > 1) {
      EXPECT_TRUE(r.deskewed);
    }
    if (k > 0) {
      EXPECT_FALSE(r.registration.degeneracy.degenerate)
          << r.registration.degeneracy.translation_eigenvalues.transpose() << " | "
          << r.registration.degeneracy.rotation_eigenvalues.transpose();
    }
  }
  EXPECT_EQ(logger->Count(core::LogLevel::kWarning), 1u);  // Scan 0 has no per-point time.
  EXPECT_TRUE(logger->Contains("no per-point time"));
  EXPECT_GT(odometry.local_map().NumKeyframes(), 2u);
  EXPECT_FALSE(odometry.MapPoints().empty());
}

TEST(LidarOdometry, MovingFromTheFirstScanIsDeskewedAfterwards) {
  // Scan 0 is already skewed; once scan 1 gives the motion, scan 0's map content is replaced
  // by its deskewed points (without that the errors stayed near 0.2 m, measured).
  const testing::Scene scene = testing::Courtyard();
  core::Vector6d twist;
  twist << 3.0, 0.0, 0.0, 0.0, 0.0, 0.2;
  LidarOdometry odometry(LidarOdometryOptions{});
  const core::SE3 T_world_0 = Pose(-10, 0, 0);
  double worst_m = 0.0, worst_deg = 0.0;
  for (int k = 0; k < 10; ++k) {
    const core::SE3 T_world_k = T_world_0 * core::ExpSE3(twist * (0.1 * k));
    const OdometryResult r =
        odometry.RegisterScan(SimulateScan(scene, T_world_k, {}, k * kTenHz, &twist));
    const core::SE3 truth = T_world_0.Inverse() * T_world_k;
    if (k >= 2) {
      worst_m = std::max(worst_m, TranslationError(r.T_map_scan, truth));
      worst_deg = std::max(worst_deg, RotationErrorDeg(r.T_map_scan, truth));
    }
  }
  std::cout << "moving from scan 0: worst error of scans 2-9 " << worst_m << " m, " << worst_deg
            << " deg\n";
  EXPECT_LT(worst_m, 0.07);
  EXPECT_LT(worst_deg, 0.25);
}

TEST(LidarOdometry, WarnsAboutBadInputAndGoesOn) {
  const testing::Scene scene = testing::Courtyard();
  core::Vector6d twist;
  twist << 2.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  auto logger = std::make_shared<core::MemoryLogger>();
  LidarOdometry odometry(LidarOdometryOptions{}, logger);
  const core::SE3 T_world_0 = Pose(-12, -2, 0);
  auto truth_at = [&](double t) { return core::ExpSE3(twist * t); };
  auto scan_at = [&](double t) {
    return SimulateScan(scene, T_world_0 * truth_at(t), {}, static_cast<std::int64_t>(t * 1e9),
                        t == 0.0 ? nullptr : &twist);
  };
  std::vector<double> times;
  for (int k = 0; k < 6; ++k) times.push_back(0.1 * k);
  for (const double t : times) odometry.RegisterScan(scan_at(t));

  core::LidarScan empty;
  empty.stamp_ns = 600'000'000;
  EXPECT_EQ(odometry.RegisterScan(empty).status, ScanStatus::kSkipped);
  core::LidarScan far = testing::MakeScan({{500, 0, 0}, {0, 300, 0}}, 700'000'000);
  EXPECT_EQ(odometry.RegisterScan(far).status, ScanStatus::kSkipped);
  core::LidarScan with_nan = scan_at(0.8);
  for (std::size_t i = 0; i < with_nan.points.size(); i += 10) {
    with_nan.points[i].position.x() = std::numeric_limits<float>::quiet_NaN();
  }
  with_nan.points[1].position.y() = std::numeric_limits<float>::infinity();
  OdometryResult r = odometry.RegisterScan(with_nan);
  EXPECT_EQ(r.status, ScanStatus::kTracked) << r.note;
  EXPECT_LT(TranslationError(r.T_map_scan, truth_at(0.8)), 0.05);
  EXPECT_EQ(odometry.RegisterScan(with_nan).status, ScanStatus::kSkipped);  // Duplicate.
  // A 2 s gap: the constant-velocity prediction bridges it.
  r = odometry.RegisterScan(scan_at(2.8));
  EXPECT_EQ(r.status, ScanStatus::kTracked) << r.note;
  EXPECT_LT(TranslationError(r.T_map_scan, truth_at(2.8)), 0.05);
  // No per-point time: no deskew, a warning once, still tracked.
  core::LidarScan no_time = scan_at(2.9);
  no_time.has_point_time = false;
  r = odometry.RegisterScan(no_time);
  EXPECT_FALSE(r.deskewed);
  EXPECT_LT(TranslationError(r.T_map_scan, truth_at(2.9)), 0.1);
  r = odometry.RegisterScan(scan_at(3.0));
  EXPECT_LT(TranslationError(r.T_map_scan, truth_at(3.0)), 0.05);

  EXPECT_TRUE(logger->Contains("usable of 0 points", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains("2 out of range", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains("non-finite", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains("duplicated", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains("bridging", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains("no per-point time", core::LogLevel::kWarning));
}

// 2 Hz scans with 45 degree yaw steps (direction changing) and no IMU.
int CountTrackingFailures(bool relocalize, int* recovered) {
  const testing::Scene scene = testing::Courtyard();
  LidarOdometryOptions options;
  options.relocalizer.enabled = relocalize;
  LidarOdometry odometry(options);
  const double yaw_steps[] = {45, 45, -45, 45, -45, -45, 45, 45, 45, -45, 45, -45};
  core::SE3 T_world = Pose(-5, -3, 10);
  const core::SE3 T_world_0 = T_world;
  core::SE3 last_estimate;
  core::SE3 last_truth;
  int failures = 0;
  *recovered = 0;
  for (int k = 0; k <= 12; ++k) {
    if (k > 0) {
      T_world = T_world * core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(
                                        yaw_steps[k - 1] * M_PI / 180, Eigen::Vector3d::UnitZ())),
                                    Eigen::Vector3d(0.6, 0.1, 0.0));
    }
    const OdometryResult r =
        odometry.RegisterScan(SimulateScan(scene, T_world, {}, k * 500'000'000LL));
    const core::SE3 truth = T_world_0.Inverse() * T_world;
    if (k > 0) {
      const core::SE3 step_estimate = last_estimate.Inverse() * r.T_map_scan;
      const core::SE3 step_truth = last_truth.Inverse() * truth;
      const bool failed = TranslationError(step_estimate, step_truth) > 0.1 ||
                          RotationErrorDeg(step_estimate, step_truth) > 1.0;
      failures += failed;
      *recovered += r.status == ScanStatus::kRecovered;
    }
    last_estimate = r.T_map_scan;
    last_truth = truth;
  }
  return failures;
}

TEST(LidarOdometry, FastYawWithoutImuIsRecovered) {
  int recovered = 0;
  const int failures = CountTrackingFailures(true, &recovered);
  int recovered_off = 0;
  const int failures_off = CountTrackingFailures(false, &recovered_off);
  std::cout << "45 deg yaw steps, 12 scan pairs: tracking failures " << failures
            << " with re-localization (" << recovered << " scans recovered), " << failures_off
            << " without\n";
  EXPECT_EQ(failures, 0);
  EXPECT_GT(recovered, 0);
  EXPECT_GT(failures_off, 0);
}

TEST(LidarOdometry, Tracks16And128RingSensors) {
  const testing::Scene scene = testing::Courtyard();
  for (const int rings : {16, 128}) {
    testing::SensorModel model;
    model.rings = rings;
    model.azimuths = rings == 16 ? 1800 : 1024;
    model.min_elevation_deg = rings == 16 ? -15.0 : -22.5;
    model.max_elevation_deg = rings == 16 ? 15.0 : 22.5;
    LidarOdometry odometry(LidarOdometryOptions{});
    double worst_m = 0.0, worst_deg = 0.0;
    for (int k = 0; k < 8; ++k) {
      const OdometryResult r = odometry.RegisterScan(
          SimulateScan(scene, Pose(-8 + 0.5 * k, 0.1 * k, 2.0 * k), model, k * kTenHz));
      const core::SE3 truth_map = Pose(-8, 0, 0).Inverse() * Pose(-8 + 0.5 * k, 0.1 * k, 2.0 * k);
      worst_m = std::max(worst_m, TranslationError(r.T_map_scan, truth_map));
      worst_deg = std::max(worst_deg, RotationErrorDeg(r.T_map_scan, truth_map));
      EXPECT_NE(r.status, ScanStatus::kPoorFit) << rings << " rings, scan " << k;
    }
    std::cout << rings << " rings: worst pose error " << worst_m << " m, " << worst_deg
              << " deg over 8 scans\n";
    EXPECT_LT(worst_m, 0.05) << rings << " rings";
    EXPECT_LT(worst_deg, 0.3) << rings << " rings";
  }
}

TEST(LidarOdometry, UpdateKeyframePosesMovesTheMapAndThePose) {
  const testing::Scene scene = testing::Courtyard();
  LidarOdometry odometry(LidarOdometryOptions{});
  for (int k = 0; k < 3; ++k) {
    odometry.RegisterScan(SimulateScan(scene, Pose(0.3 * k, 0, 0), {}, k * kTenHz));
  }
  const core::SE3 before = odometry.pose();
  const core::SE3 shift(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 5, 0));
  odometry.UpdateKeyframePoses({{0, shift * *odometry.local_map().KeyframePose(0)}});
  EXPECT_LT(TranslationError(odometry.pose(), shift * before), 1e-9);
  const OdometryResult r =
      odometry.RegisterScan(SimulateScan(scene, Pose(0.9, 0, 0), {}, 3 * kTenHz));
  EXPECT_LT(TranslationError(r.T_map_scan, shift * core::SE3(Eigen::Quaterniond::Identity(),
                                                             Eigen::Vector3d(0.9, 0, 0))),
            0.03);
}

// lidar.max_correction_m: a registration that moves the pose farther from the prediction than
// this is a tracking failure (a slide along a degenerate axis, a re-localization onto a wrong
// fit) and the prediction is kept. The same scan with a 0.3 m wrong prediction: corrected with
// the default 5 m, rejected with 0.1 m.
TEST(LidarOdometry, ACorrectionLargerThanTheLimitIsRejected) {
  const testing::Scene scene = testing::Courtyard();
  for (const double limit : {5.0, 0.1}) {
    LidarOdometryOptions o;
    o.max_correction_m = limit;
    auto logger = std::make_shared<core::MemoryLogger>();
    LidarOdometry odometry(o, logger);
    for (int k = 0; k < 3; ++k)
      odometry.RegisterScan(SimulateScan(scene, Pose(0.3 * k, 0, 0), {}, k * kTenHz),
                            core::SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.3, 0, 0)));
    // The true step is 0.3 m along x; the prediction says 0.6 m.
    const core::SE3 wrong(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.6, 0, 0));
    const OdometryResult r =
        odometry.RegisterScan(SimulateScan(scene, Pose(0.9, 0, 0), {}, 3 * kTenHz), wrong);
    const core::SE3 truth(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.9, 0, 0));
    if (limit > 1.0) {
      EXPECT_EQ(r.status, ScanStatus::kTracked);
      EXPECT_LT(TranslationError(r.T_map_scan, truth), 0.03);
    } else {
      EXPECT_EQ(r.status, ScanStatus::kPoorFit);
      EXPECT_LT(TranslationError(r.T_map_scan, r.T_map_predicted), 1e-12);
      EXPECT_TRUE(r.registration.hessian.isZero(0.0));  // it described the rejected pose
      EXPECT_NE(r.note.find("max_correction_m"), std::string::npos) << r.note;
      bool logged = false;
      for (const auto& rec : logger->records())
        logged = logged || rec.message.find("max_correction_m") != std::string::npos;
      EXPECT_TRUE(logged);
    }
  }
}

TEST(LidarOdometryOptions, VisitDrivesAConfigSection) {
  const auto options = core::LoadConfigDefaults<LidarOdometryOptions>(
      {{"registration.max_iterations", "7"}, {"map.voxel_size_m", "0.5"}});
  EXPECT_EQ(options.registration.max_iterations, 7);
  EXPECT_DOUBLE_EQ(options.map.voxel_size_m, 0.5);
  LidarOdometryOptions defaults;
  const std::string yaml = core::WriteYaml(core::VisitOf(defaults));
  EXPECT_NE(yaml.find("relocalizer"), std::string::npos);
  EXPECT_NE(yaml.find("max_points_per_voxel"), std::string::npos);
  EXPECT_THROW(core::LoadConfigDefaults<LidarOdometryOptions>({{"map.voxel_size_m", "-1"}}),
               std::exception);
}

}  // namespace
}  // namespace fieldslam::frontends::lidar
