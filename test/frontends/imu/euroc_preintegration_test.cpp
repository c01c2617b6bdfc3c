// Real IMU: EuRoC V1_02_medium (40 s, flying) preintegrated over consecutive 1 s intervals with
// the ground-truth biases, against the ground-truth relative motion; consistency (NEES) with the
// nominal sensor.yaml noise and with the inflated noise of configs/euroc.yaml.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/config.hpp"
#include "frontends/imu/imu_preintegrator.hpp"
#include "frontends/imu/motion_initializer.hpp"
#include "test/support/data.hpp"
#include "test/support/euroc_csv.hpp"
#include "test/support/imu_simulator.hpp"

namespace fieldslam::frontends::imu {
namespace {

constexpr const char* kData = "euroc_v102_imu_gt";

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// EuRoC's nominal ADIS16448 densities (mav0/imu0/sensor.yaml).
ImuOptions NominalEurocOptions() {
  ImuOptions o;
  o.gyro_noise_density = 1.6968e-4;
  o.accel_noise_density = 2.0e-3;
  o.gyro_random_walk = 1.9393e-5;
  o.accel_random_walk = 3.0e-3;
  return o;
}

// The reference of the issue: plain Euler (each sample held over its step, rotation at the step
// start), deltas only.
struct EulerDeltas {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero(), position = Eigen::Vector3d::Zero();
};
EulerDeltas IntegrateEuler(const std::vector<core::ImuSample>& imu, core::Timestamp t0,
                           core::Timestamp t1, const core::ImuBias& bias) {
  EulerDeltas d;
  for (std::size_t k = 0; k + 1 < imu.size(); ++k) {
    if (imu[k].stamp_ns < t0 || imu[k].stamp_ns >= t1) continue;
    const double dt = core::ToSeconds(imu[k + 1].stamp_ns - imu[k].stamp_ns);
    const Eigen::Vector3d a = imu[k].accel - bias.accel;
    d.position += d.velocity * dt + 0.5 * (d.rotation * a) * dt * dt;
    d.velocity += (d.rotation * a) * dt;
    d.rotation = (d.rotation * core::ExpSO3((imu[k].gyro - bias.gyro) * dt)).normalized();
  }
  return d;
}

struct IntervalErrors {
  std::vector<double> rotation_deg, velocity_mps, position_m, nees;
  std::vector<double> euler_rotation_deg, euler_velocity_mps, euler_position_m;
};

// Preintegrates every 1 s interval [gt[k], gt[k + 40]] (gt at 40 Hz) inside the IMU span.
IntervalErrors Evaluate(const std::vector<core::ImuSample>& imu,
                        const std::vector<core::NavState>& gt, const ImuOptions& options) {
  IntervalErrors e;
  const Eigen::Vector3d g(0.0, 0.0, -options.gravity_magnitude);
  std::size_t i = 0;
  while (i < gt.size() && gt[i].stamp_ns <= imu.front().stamp_ns) ++i;
  while (true) {
    std::size_t j = i;
    while (j < gt.size() && gt[j].stamp_ns < gt[i].stamp_ns + core::kNanosPerSecond) ++j;
    if (j >= gt.size() || gt[j].stamp_ns > imu.back().stamp_ns) break;
    const core::NavState& a = gt[i];
    const core::NavState& b = gt[j];
    const core::PreintegratedImu m = Preintegrate(
        imu, a.stamp_ns, b.stamp_ns, core::ImuBias{a.gyro_bias, a.accel_bias}, options);
    const test::TrueDeltas truth = test::DeltasBetween(a, b, g);
    Eigen::Matrix<double, 9, 1> err;
    err << core::LogSO3(truth.rotation.conjugate() * m.delta_rotation),
        m.delta_velocity - truth.velocity, m.delta_position - truth.position;
    e.rotation_deg.push_back(err.head<3>().norm() * 180.0 / M_PI);
    e.velocity_mps.push_back(err.segment<3>(3).norm());
    e.position_m.push_back(err.tail<3>().norm());
    const Eigen::Matrix<double, 9, 9> cov = m.covariance.topLeftCorner<9, 9>();
    e.nees.push_back(err.dot(cov.ldlt().solve(err)));
    const EulerDeltas euler =
        IntegrateEuler(imu, a.stamp_ns, b.stamp_ns, core::ImuBias{a.gyro_bias, a.accel_bias});
    e.euler_rotation_deg.push_back(core::AngleOf(truth.rotation.conjugate() * euler.rotation) *
                                   180.0 / M_PI);
    e.euler_velocity_mps.push_back((euler.velocity - truth.velocity).norm());
    e.euler_position_m.push_back((euler.position - truth.position).norm());
    i = j;
  }
  return e;
}

class EurocPreintegration : public ::testing::Test {
 protected:
  void SetUp() override {
    FIELDSLAM_REQUIRE_SHARED_DATA(kData);
    imu_ = test::ReadEurocImuCsv(test::SharedDataPath(std::string(kData) + "/mav0/imu0/data.csv"));
    gt_ = test::ReadEurocGroundTruthCsv(
        test::SharedDataPath(std::string(kData) + "/mav0/gt0/data.csv"));
  }
  std::vector<core::ImuSample> imu_;
  std::vector<core::NavState> gt_;
};

TEST_F(EurocPreintegration, PredictsGroundTruthRelativeMotionOverOneSecond) {
  const IntervalErrors e = Evaluate(imu_, gt_, NominalEurocOptions());
  ASSERT_GE(e.rotation_deg.size(), 30u);
  const double rot = Median(e.rotation_deg), vel = Median(e.velocity_mps),
               pos = Median(e.position_m);
  std::printf(
      "[ euroc ] %zu intervals of 1 s: median rotation %.4f deg, velocity %.4f m/s, "
      "position %.4f m\n",
      e.rotation_deg.size(), rot, vel, pos);
  std::printf(
      "[ euroc ] plain Euler reference: median rotation %.4f deg, velocity %.4f m/s, "
      "position %.4f m\n",
      Median(e.euler_rotation_deg), Median(e.euler_velocity_mps), Median(e.euler_position_m));
  EXPECT_LT(rot, 0.12);
  EXPECT_LT(vel, 0.06);
  EXPECT_LT(pos, 0.035);
}

TEST_F(EurocPreintegration, InflatedNoiseOfTheConfigIsConsistent) {
  const ImuOptions configured = core::LoadConfigSection<ImuOptions>(
      FIELDSLAM_TEST_SOURCE_DIR "/../configs/euroc.yaml", "imu");
  const double nees_nominal = Mean(Evaluate(imu_, gt_, NominalEurocOptions()).nees);
  const double nees_configured = Mean(Evaluate(imu_, gt_, configured).nees);
  std::printf(
      "[ euroc ] mean NEES (9 dof) nominal sensor.yaml noise: %.1f; configs/euroc.yaml "
      "(gyro %.3g rad/s/sqrt(Hz), accel %.3g m/s^2/sqrt(Hz)): %.2f\n",
      nees_nominal, configured.gyro_noise_density, configured.accel_noise_density, nees_configured);
  EXPECT_GT(nees_nominal, 100.0);  // the nominal densities are far too optimistic here
  EXPECT_GT(nees_configured, 3.0);
  EXPECT_LT(nees_configured, 27.0);
}

// Motion-based initialization on real data: ground-truth poses stand in for the odometry of the
// first keyframes (every 0.5 s over 5 s); the gyro bias starts at zero.
TEST_F(EurocPreintegration, MotionInitializationFindsGravityVelocityAndGyroBias) {
  const ImuOptions options = core::LoadConfigSection<ImuOptions>(
      FIELDSLAM_TEST_SOURCE_DIR "/../configs/euroc.yaml", "imu");
  std::size_t first = 0;
  while (gt_[first].stamp_ns <= imu_.front().stamp_ns) ++first;
  std::vector<core::SE3> poses;
  std::vector<core::NavState> keyframes;
  for (std::size_t k = first; k <= first + 200 && k < gt_.size(); k += 20) {
    keyframes.push_back(gt_[k]);
    poses.push_back(gt_[k].T_world_body);
  }
  std::vector<core::PreintegratedImu> intervals;
  for (std::size_t k = 0; k + 1 < keyframes.size(); ++k) {
    const core::ImuBias start{Eigen::Vector3d::Zero(), keyframes[k].accel_bias};
    intervals.push_back(
        Preintegrate(imu_, keyframes[k].stamp_ns, keyframes[k + 1].stamp_ns, start, options));
  }
  const MotionInitResult r = MotionInitializer(options).Initialize(poses, intervals);
  ASSERT_TRUE(r.success) << r.reason;
  const double gravity_angle_deg =
      std::acos(std::min(1.0, r.gravity_odom.normalized().dot(-Eigen::Vector3d::UnitZ()))) * 180.0 /
      M_PI;
  double max_velocity_error = 0.0;
  for (std::size_t k = 0; k < keyframes.size(); ++k) {
    max_velocity_error =
        std::max(max_velocity_error, (r.velocities_odom[k] - keyframes[k].v_world).norm());
  }
  const double gyro_bias_error = (r.bias.gyro - keyframes.front().gyro_bias).norm();
  std::printf(
      "[ euroc ] motion init over %zu keyframes: |g| unconstrained %.3f m/s^2, gravity "
      "direction error %.3f deg, max velocity error %.3f m/s, gyro bias error %.2e rad/s, "
      "residual RMS %.4f\n",
      keyframes.size(), r.unconstrained_gravity_norm, gravity_angle_deg, max_velocity_error,
      gyro_bias_error, r.residual_rms);
  EXPECT_LT(gravity_angle_deg, 1.0);
  EXPECT_LT(max_velocity_error, 0.1);
  EXPECT_LT(gyro_bias_error, 5e-3);
}

}  // namespace
}  // namespace fieldslam::frontends::imu
