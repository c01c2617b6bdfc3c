#include "sim/imu_model.hpp"

#include <cmath>

#include "core/se3.hpp"
#include "core/units.hpp"

namespace fieldslam::sim {

ImuNoiseModel::ImuNoiseModel(const ImuOptions& options, std::uint64_t seed)
    : o_(options), rng_(seed) {
  for (int i = 0; i < 3; ++i) bg_[i] = rng_.Normal(0.0, o_.gyroscope_initial_bias_std);
  for (int i = 0; i < 3; ++i) ba_[i] = rng_.Normal(0.0, o_.accelerometer_initial_bias_std);
  const double m = core::DegToRad(o_.misalignment_deg);
  mg_.setIdentity();
  ma_.setIdentity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (r == c) continue;
      mg_(r, c) = m > 0 ? rng_.Normal(0.0, m) : 0.0;
      ma_(r, c) = m > 0 ? rng_.Normal(0.0, m) : 0.0;
    }
  }
}

void ImuNoiseModel::Measure(const Eigen::Vector3d& true_gyro, const Eigen::Vector3d& true_accel,
                            Eigen::Vector3d* gyro, Eigen::Vector3d* accel) {
  const double sqrt_rate = std::sqrt(o_.rate_hz), sqrt_dt = 1.0 / sqrt_rate;
  Eigen::Vector3d ng, na;
  for (int i = 0; i < 3; ++i) ng[i] = rng_.Normal() * o_.gyroscope_noise_density * sqrt_rate;
  for (int i = 0; i < 3; ++i) na[i] = rng_.Normal() * o_.accelerometer_noise_density * sqrt_rate;
  *gyro = mg_ * true_gyro + bg_ + ng;
  *accel = ma_ * true_accel + ba_ + na;
  for (int i = 0; i < 3; ++i) bg_[i] += rng_.Normal() * o_.gyroscope_random_walk * sqrt_dt;
  for (int i = 0; i < 3; ++i) ba_[i] += rng_.Normal() * o_.accelerometer_random_walk * sqrt_dt;
}

ImuLog SimulateImu(const Trajectory& trajectory, const ImuOptions& options,
                   core::Timestamp start_ns, std::uint64_t seed) {
  ImuLog log;
  ImuNoiseModel noise(options, seed);
  const auto n = static_cast<std::int64_t>(std::floor(trajectory.duration() * options.rate_hz)) + 1;
  log.samples.reserve(static_cast<std::size_t>(n));
  const Eigen::Vector3d g(0.0, 0.0, -options.gravity_mps2);
  for (std::int64_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / options.rate_hz;
    const MotionState s = trajectory.Evaluate(t);
    const Eigen::Vector3d f = s.T_world_body.rotation.conjugate() * (s.a_world - g);
    core::ImuSample sample;
    sample.stamp_ns = SampleStamp(start_ns, k, options.rate_hz);
    log.gyro_bias.push_back(noise.gyro_bias());
    log.accel_bias.push_back(noise.accel_bias());
    noise.Measure(s.omega_body, f, &sample.gyro, &sample.accel);
    log.samples.push_back(sample);
  }
  return log;
}

}  // namespace fieldslam::sim
