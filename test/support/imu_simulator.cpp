#include "test/support/imu_simulator.hpp"

#include <cmath>
#include <random>

#include "core/se3.hpp"

namespace fieldslam::test {

namespace {

Eigen::Vector3d BodyRate(double t, double s) {
  return s * Eigen::Vector3d(0.3 * std::sin(1.1 * t) + 0.1, 0.2 * std::cos(0.7 * t),
                             0.5 * std::sin(0.4 * t) + 0.2);
}

// p(t) = s * (2 sin(0.5 t), 1.5 cos(0.3 t), 0.3 sin(0.8 t)), and its derivatives.
Eigen::Vector3d Position(double t, double s) {
  return s *
         Eigen::Vector3d(2.0 * std::sin(0.5 * t), 1.5 * std::cos(0.3 * t), 0.3 * std::sin(0.8 * t));
}
Eigen::Vector3d Velocity(double t, double s) {
  return s * Eigen::Vector3d(1.0 * std::cos(0.5 * t), -0.45 * std::sin(0.3 * t),
                             0.24 * std::cos(0.8 * t));
}
Eigen::Vector3d Acceleration(double t, double s) {
  return s * Eigen::Vector3d(-0.5 * std::sin(0.5 * t), -0.135 * std::cos(0.3 * t),
                             -0.192 * std::sin(0.8 * t));
}

}  // namespace

ImuSimulation SimulateImu(const ImuSimOptions& o) {
  ImuSimulation sim;
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d g(0.0, 0.0, -o.gravity_magnitude);
  const double dt = 1.0 / o.rate_hz;
  const int n = static_cast<int>(std::lround(o.duration_s * o.rate_hz)) + 1;
  const int substeps = std::max(1, static_cast<int>(std::lround(1e4 * dt)));
  const double h = dt / substeps;
  const double sigma_g = o.gyro_noise_density / std::sqrt(dt);
  const double sigma_a = o.accel_noise_density / std::sqrt(dt);

  Eigen::Quaterniond q = core::ExpSO3(Eigen::Vector3d(0.2, -0.1, 0.7));
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    if (k > 0) {
      for (int s = 0; s < substeps; ++s) {
        const double tm = (k - 1) * dt + (s + 0.5) * h;
        q = (q * core::ExpSO3(BodyRate(tm, o.motion_scale) * h)).normalized();
      }
    }
    core::NavState state;
    state.stamp_ns = o.start_ns + core::FromSeconds(t);
    state.T_world_body = core::SE3(q, Position(t, o.motion_scale));
    state.v_world = Velocity(t, o.motion_scale);
    state.gyro_bias = o.bias.gyro;
    state.accel_bias = o.bias.accel;

    core::ImuSample sample;
    sample.stamp_ns = state.stamp_ns;
    const Eigen::Vector3d noise_g(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d noise_a(normal(rng), normal(rng), normal(rng));
    sample.gyro = BodyRate(t, o.motion_scale) + o.bias.gyro + sigma_g * noise_g;
    sample.accel =
        q.conjugate() * (Acceleration(t, o.motion_scale) - g) + o.bias.accel + sigma_a * noise_a;
    sim.samples.push_back(sample);
    sim.truth.push_back(state);
  }
  return sim;
}

TrueDeltas DeltasBetween(const core::NavState& i, const core::NavState& j,
                         const Eigen::Vector3d& g) {
  const double dt = core::ToSeconds(j.stamp_ns - i.stamp_ns);
  const Eigen::Quaterniond q_i_inv = i.T_world_body.rotation.conjugate();
  TrueDeltas d;
  d.rotation = q_i_inv * j.T_world_body.rotation;
  d.velocity = q_i_inv * (j.v_world - i.v_world - g * dt);
  d.position = q_i_inv * (j.T_world_body.translation - i.T_world_body.translation - i.v_world * dt -
                          0.5 * g * dt * dt);
  return d;
}

}  // namespace fieldslam::test
