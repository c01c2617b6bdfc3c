// The deskew models on an accelerating sensor: continuous time (each sweep's begin and
// end pose), constant velocity, and an externally supplied sweep motion (the IMU's role).
#include "frontends/lidar/deskew.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "frontends/lidar/lidar_odometry.hpp"
#include "test/frontends/lidar/lidar_test_support.hpp"

namespace fieldslam::frontends::lidar {
namespace {

using testing::Pose;
using testing::RotationErrorDeg;
using testing::TranslationError;

constexpr std::int64_t kTenHz = 100'000'000;
constexpr double kAccel = 4.0;             // m/s^2 forward, as the moving Ouster (docs/LIDAR.md).
constexpr double kSpeed0 = 1.0;            // m/s at t = 0.
constexpr double kYawRate = 0.2;           // rad/s.
constexpr double kCtBoundMm = 10.0;        // Measured 5.3 mm (constant velocity: 78 mm).
constexpr double kExternalBoundMm = 10.0;  // Measured 3.0 mm.

// The sensor at absolute time t (s): accelerating along the start heading while yawing.
core::SE3 TruthAt(double t) {
  const core::SE3 motion(
      Eigen::Quaterniond(Eigen::AngleAxisd(kYawRate * t, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(kSpeed0 * t + 0.5 * kAccel * t * t, 0.0, 0.0));
  return Pose(-12, -1, 0) * motion;
}

struct Errors {
  double worst_mm = 0.0;
  double worst_deg = 0.0;
  bool all_tracked = true;
  bool all_deskewed = true;
};

// Per-frame motion errors of scans 1..9 against the truth; `external` feeds the true motion
// (to the previous stamp and over each sweep) as a MotionPrediction.
Errors RunAccelerating(const std::string& model, bool external) {
  const testing::Scene scene = testing::Courtyard();
  LidarOdometryOptions options;
  options.deskew_model = model;
  LidarOdometry odometry(options);
  Errors e;
  core::SE3 previous;
  for (int k = 0; k < 10; ++k) {
    const double t0 = 0.1 * k;
    const core::LidarScan scan = testing::SimulateScanAlong(
        scene, [&](double t) { return TruthAt(t0 + t); }, {}, k * kTenHz);
    MotionPrediction prediction;
    if (external) {
      if (k > 0) prediction.T_previous_current = TruthAt(t0 - 0.1).Inverse() * TruthAt(t0);
      prediction.T_stamp_at = [t0](double t) { return TruthAt(t0).Inverse() * TruthAt(t0 + t); };
    }
    const OdometryResult r = odometry.RegisterScan(scan, prediction);
    if (k > 0) {
      const core::SE3 step = previous.Inverse() * r.T_map_scan;
      const core::SE3 truth = TruthAt(t0 - 0.1).Inverse() * TruthAt(t0);
      std::cout << "  " << model << (external ? " + external" : "") << " frame " << k << ": "
                << 1000 * TranslationError(step, truth) << " mm, " << RotationErrorDeg(step, truth)
                << " deg " << ToString(r.status) << "\n";
      e.worst_mm = std::max(e.worst_mm, 1000 * TranslationError(step, truth));
      e.worst_deg = std::max(e.worst_deg, RotationErrorDeg(step, truth));
      e.all_tracked = e.all_tracked && r.status == ScanStatus::kTracked;
      e.all_deskewed = e.all_deskewed && r.deskewed;
      EXPECT_TRUE(r.registration.hessian.allFinite());
      EXPECT_GT(r.registration.hessian.trace(), 0.0);
      EXPECT_GT(r.registration.inliers, 0u);
    }
    previous = r.T_map_scan;
  }
  std::cout << model << (external ? " + external sweep motion" : "") << ": worst per-frame error "
            << e.worst_mm << " mm, " << e.worst_deg << " deg\n";
  return e;
}

TEST(Deskew, ContinuousTimeFollowsAnAcceleratingSensor) {
  const Errors ct = RunAccelerating("continuous_time", false);
  const Errors cv = RunAccelerating("constant_velocity", false);
  EXPECT_TRUE(ct.all_tracked);
  EXPECT_TRUE(ct.all_deskewed);
  EXPECT_LT(ct.worst_mm, kCtBoundMm);
  EXPECT_LT(ct.worst_deg, 0.1);
  EXPECT_LT(ct.worst_mm, cv.worst_mm);  // The point of the model.
}

// A sensor read at a fifth of its rate (10 Hz sweeps, one every 0.5 s) that turns fast: after a
// second at rest the heading swings by 130 deg over 4 s (up to 102 deg/s) as it speeds up to
// 1.5 m/s. Worst per-step error over the scans, with `gap_velocity_weight`.
double WorstStepAtAFifthOfTheRate(double gap_velocity_weight) {
  const testing::Scene scene = testing::Courtyard();
  const auto truth = [](double t) {
    const double m = std::max(0.0, t - 1.0);  // at rest for the first second
    const double yaw = 0.5 * (130.0 * M_PI / 180.0) * (1.0 - std::cos(2.0 * M_PI * m / 4.0));
    const double x = m < 1.0 ? 0.75 * m * m : 0.75 + 1.5 * (m - 1.0);  // 1.5 m/s^2 to 1.5 m/s
    return Pose(-12, -1, 0) *
           core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                     Eigen::Vector3d(x, 0.0, 0.0));
  };
  LidarOdometryOptions options;
  options.deskew_gap_velocity_weight = gap_velocity_weight;
  LidarOdometry odometry(options);
  double worst = 0.0;
  core::SE3 previous;
  for (int k = 0; k < 11; ++k) {
    const double t0 = 0.5 * k;
    const OdometryResult r = odometry.RegisterScan(testing::SimulateScanAlong(
        scene, [&](double t) { return truth(t0 + t); }, {}, 5 * k * kTenHz));
    if (k > 0) {
      const core::SE3 step = previous.Inverse() * r.T_map_scan;
      const double error = TranslationError(step, truth(t0 - 0.5).Inverse() * truth(t0));
      std::cout << "  gap velocity weight " << gap_velocity_weight << ", step " << k << ": "
                << 1000 * error << " mm " << ToString(r.status) << "\n";
      worst = std::max(worst, error);
    }
    previous = r.T_map_scan;
  }
  return worst;
}

TEST(Deskew, ContinuousTimeAtAFifthOfTheRateHoldsTheSweepToTheMeanVelocity) {
  const double with_prior = WorstStepAtAFifthOfTheRate(0.1);
  const double without = WorstStepAtAFifthOfTheRate(0.0);
  std::cout << "worst step: " << 1000 * with_prior << " mm with the velocity prior, "
            << 1000 * without << " mm without\n";
  EXPECT_LT(with_prior, 0.03);  // Measured 14.5 mm (without: 16.8 mm).
}

TEST(Deskew, ExternalSweepMotionDeskewsEachReturn) {
  // The true motion over each sweep overrides the model (here constant velocity).
  const Errors e = RunAccelerating("constant_velocity", true);
  EXPECT_TRUE(e.all_tracked);
  EXPECT_TRUE(e.all_deskewed);
  EXPECT_LT(e.worst_mm, kExternalBoundMm);
  EXPECT_LT(e.worst_deg, 0.1);
}

TEST(Deskew, ANonFiniteExternalMotionIsIgnoredWithAWarning) {
  const testing::Scene scene = testing::Courtyard();
  auto logger = std::make_shared<core::MemoryLogger>();
  LidarOdometry odometry(LidarOdometryOptions{}, logger);
  for (int k = 0; k < 4; ++k) {
    const double t0 = 0.1 * k;
    MotionPrediction prediction;
    if (k == 2) {
      prediction.T_stamp_at = [](double t) {
        return core::SE3(Eigen::Quaterniond::Identity(),
                         Eigen::Vector3d(t > 0.05 ? std::nan("") : 0.0, 0.0, 0.0));
      };
    }
    const OdometryResult r =
        odometry.RegisterScan(testing::SimulateScanAlong(
                                  scene, [&](double t) { return TruthAt(t0 + t); }, {}, k * kTenHz),
                              prediction);
    EXPECT_TRUE(r.T_map_scan.translation.allFinite()) << "scan " << k;
    EXPECT_NE(r.status, ScanStatus::kSkipped) << r.note;
    if (k > 0) {
      const core::SE3 truth = TruthAt(0.0).Inverse() * TruthAt(t0);
      EXPECT_LT(TranslationError(r.T_map_scan, truth), 0.02) << "scan " << k;
    }
  }
  EXPECT_TRUE(logger->Contains("external sweep motion is not finite"));
}

TEST(Deskew, DeskewWithMotionMatchesTheTwistForAConstantTwist) {
  core::Vector6d xi;
  xi << 2.0, 0.5, 0.0, 0.1, 0.0, 0.6;
  TimedPoints in;
  for (int i = 0; i < 50; ++i) {
    in.points.emplace_back(10.0 * std::cos(0.1 * i), 5.0 * std::sin(0.1 * i), 1.0);
    in.time_s.push_back(0.002 * i);
  }
  const auto a = DeskewWithTwist(in, xi);
  const auto b = DeskewWithMotion(in, [&](double t) { return core::ExpSE3(xi * t); });
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).norm());
  // DeskewWithTwist is second order in the rotation (|phi|^2 |v| / 6 = 1.2e-4 m here).
  EXPECT_LT(worst, 3e-4);
  EXPECT_DOUBLE_EQ(SweepDuration(in), 0.098);
  // Downsampling keeps measured points with their own times, in input order.
  const TimedPoints down = VoxelDownsampleTimed(in, 3.0);
  ASSERT_EQ(down.points.size(), down.time_s.size());
  ASSERT_GT(down.points.size(), 1u);
  ASSERT_LT(down.points.size(), in.points.size());
  std::size_t j = 0;
  for (std::size_t i = 0; i < down.points.size(); ++i) {
    while (j < in.points.size() && in.points[j] != down.points[i]) ++j;
    ASSERT_LT(j, in.points.size());
    EXPECT_EQ(down.time_s[i], in.time_s[j]);
  }
}

}  // namespace
}  // namespace fieldslam::frontends::lidar
