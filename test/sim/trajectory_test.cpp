// Trajectory: spline derivatives, continuity of acceleration and rates, IMU kinematics.
#include "sim/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/se3.hpp"
#include "sim/imu_model.hpp"

namespace fieldslam::sim {
namespace {

Route Wiggle() {
  Route r;
  for (double s = 0; s <= 200; s += 0.5) r.points.emplace_back(s, 5 * std::sin(s / 15.0), 2.5);
  return r;
}

/// `duration_s` of motion (1 s knots, 3 s ramps, 9.81 m/s^2) after `still_s` at rest.
TrajectoryTiming Lasting(double duration_s, double still_s = 0.0) {
  TrajectoryTiming t;
  t.duration_s = duration_s;
  t.knot_interval_s = 1.0;
  t.ramp_s = 3.0;
  t.gravity_mps2 = 9.81;
  t.still_s = still_s;
  return t;
}

TEST(QuinticBSpline, DerivativesMatchFiniteDifferences) {
  std::vector<double> c = {0, 1, -2, 3, 0.5, 4, -1, 2, 0};
  QuinticBSpline<double> s(c, 0.7);
  for (double t = 0.05; t < s.duration() - 0.05; t += 0.13) {
    for (int k = 0; k < 4; ++k) {
      const double h = 1e-5;
      const double fd = (s.Evaluate(t + h, k) - s.Evaluate(t - h, k)) / (2 * h);
      EXPECT_NEAR(s.Evaluate(t, k + 1), fd, 1e-4 * (1 + std::abs(fd))) << "t " << t << " k " << k;
    }
  }
}

TEST(Trajectory, AccelerationAndRatesAreContinuousAndRealistic) {
  const Trajectory traj(Wiggle(), Lasting(60.0));
  double max_speed = 0, max_rate = 0, max_jump_a = 0, max_jump_w = 0;
  MotionState prev = traj.Evaluate(0.0);
  const double dt = 1e-3;
  for (double t = dt; t <= 60.0; t += dt) {
    const MotionState s = traj.Evaluate(t);
    max_speed = std::max(max_speed, s.v_world.norm());
    max_rate = std::max(max_rate, s.omega_body.norm());
    max_jump_a = std::max(max_jump_a, (s.a_world - prev.a_world).norm());
    max_jump_w = std::max(max_jump_w, (s.omega_body - prev.omega_body).norm());
    prev = s;
  }
  std::printf("max speed %.2f m/s, max rate %.2f rad/s, max |da| per ms %.2e, |dw| %.2e\n",
              max_speed, max_rate, max_jump_a, max_jump_w);
  EXPECT_LT(max_speed, 8.0);
  EXPECT_GT(max_speed, 1.0);
  EXPECT_LT(max_rate, 2.0);
  // Continuous acceleration: a 1 ms step changes it by far less than jerk bound * 1 ms.
  EXPECT_LT(max_jump_a, 0.02);
  EXPECT_LT(max_jump_w, 0.02);
}

TEST(Trajectory, VelocityIsTheDerivativeOfPositionAndOmegaOfAttitude) {
  const Trajectory traj(Wiggle(), Lasting(60.0));
  for (double t = 1.0; t < 59.0; t += 3.7) {
    const double h = 1e-4;
    const MotionState s = traj.Evaluate(t);
    const Eigen::Vector3d v_fd =
        (traj.Pose(t + h).translation - traj.Pose(t - h).translation) / (2 * h);
    EXPECT_LT((s.v_world - v_fd).norm(), 1e-6);
    const Eigen::Vector3d w_fd =
        core::LogSO3(traj.Pose(t - h).rotation.conjugate() * traj.Pose(t + h).rotation) / (2 * h);
    EXPECT_LT((s.omega_body - w_fd).norm(), 1e-6);
  }
}

/// Integrates a noise-free IMU log of `traj` (1 kHz, midpoint rule) from its start state and
/// expects to land on its end state.
void ExpectNoiselessImuIntegratesBack(const Trajectory& traj) {
  ImuOptions o;
  o.rate_hz = 1000.0;
  o.gyroscope_noise_density = o.gyroscope_random_walk = 0.0;
  o.accelerometer_noise_density = o.accelerometer_random_walk = 0.0;
  o.gyroscope_initial_bias_std = o.accelerometer_initial_bias_std = 0.0;
  const ImuLog log = SimulateImu(traj, o, 0, 1);
  const MotionState s0 = traj.Evaluate(0.0);
  Eigen::Quaterniond q = s0.T_world_body.rotation;
  Eigen::Vector3d p = s0.T_world_body.translation, v = s0.v_world;
  const Eigen::Vector3d g(0, 0, -9.81);
  const double dt = 1.0 / o.rate_hz;
  for (std::size_t i = 0; i + 1 < log.samples.size(); ++i) {
    // Midpoint integration with the average of consecutive samples.
    const auto& a0 = log.samples[i];
    const auto& a1 = log.samples[i + 1];
    const Eigen::Quaterniond q1 = q * core::ExpSO3(0.5 * dt * (a0.gyro + a1.gyro));
    const Eigen::Vector3d acc = 0.5 * (q * a0.accel + q1 * a1.accel) + g;
    p += v * dt + 0.5 * acc * dt * dt;
    v += acc * dt;
    q = q1.normalized();
  }
  const MotionState s1 = traj.Evaluate(traj.duration());
  EXPECT_LT((p - s1.T_world_body.translation).norm(), 0.05);
  EXPECT_LT(core::AngleOf(q.conjugate() * s1.T_world_body.rotation), 1e-3);
}

TEST(Trajectory, NoiselessImuIntegratesBackToTheTrajectory) {
  ExpectNoiselessImuIntegratesBack(Trajectory(Wiggle(), Lasting(20.0)));
}

TEST(Trajectory, AStillStartRestsThenLeavesRestSmoothly) {
  const Trajectory moving(Wiggle(), Lasting(60.0));
  const Trajectory still(Wiggle(), Lasting(60.0, 2.0));
  EXPECT_NEAR(still.duration(), 62.0, 1e-9);
  const Eigen::Vector3d start = Wiggle().points.front();
  for (double t = 0.0; t <= 2.0; t += 0.25) {
    const MotionState s = still.Evaluate(t);
    EXPECT_LT((s.T_world_body.translation - start).norm(), 1e-9) << t;
    EXPECT_LT(s.v_world.norm() + s.a_world.norm() + s.omega_body.norm(), 1e-9) << t;
  }
  // Without a still start the spline starts at about 0.2 m/s; with one it leaves rest with
  // every derivative continuous (no velocity step the IMU would not see).
  EXPECT_GT(moving.Evaluate(0.0).v_world.norm(), 0.1);
  EXPECT_LT(still.Evaluate(2.0 + 1e-3).v_world.norm(), 1e-6);
  EXPECT_LT(still.Evaluate(2.0 + 1e-3).a_world.norm(), 1e-3);
  // Both reach the route's end at rest.
  EXPECT_LT((still.Pose(still.duration()).translation - moving.Pose(60.0).translation).norm(),
            0.01);
}

TEST(Trajectory, NoiselessImuIntegratesBackToTheTrajectoryAfterAStillStart) {
  ExpectNoiselessImuIntegratesBack(Trajectory(Wiggle(), Lasting(20.0, 2.0)));
}

}  // namespace
}  // namespace fieldslam::sim
