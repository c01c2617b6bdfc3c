#pragma once
/// A small IMU generator for tests: a smooth 3D trajectory with known body rates and world
/// accelerations, sampled like a real IMU (bias and white noise optional), with the true state at
/// every sample. Rotation is integrated at 10 kHz with the mid-step rate (error ~1e-9 rad).

#include <cstdint>
#include <vector>

#include "core/measurements.hpp"
#include "core/preintegrated_imu.hpp"
#include "core/state.hpp"

namespace fieldslam::test {

/// What to simulate.
struct ImuSimOptions {
  double rate_hz = 200.0;                    ///< Sample rate, Hz.
  double duration_s = 2.0;                   ///< Length, s.
  core::Timestamp start_ns = 1'000'000'000;  ///< Stamp of the first sample, ns.
  double gyro_noise_density = 0.0;           ///< White noise, rad/s/sqrt(Hz).
  double accel_noise_density = 0.0;          ///< White noise, m/s^2/sqrt(Hz).
  core::ImuBias bias;                        ///< Constant biases added to the samples.
  double gravity_magnitude = 9.81;           ///< |g|, m/s^2, world gravity (0, 0, -|g|).
  double motion_scale = 1.0;                 ///< Scales rates and accelerations (0: at rest).
  std::uint32_t seed = 1;                    ///< Noise seed.
};

/// Samples and the true state (pose, velocity, biases) at each sample.
struct ImuSimulation {
  std::vector<core::ImuSample> samples;  ///< IMU samples.
  std::vector<core::NavState> truth;     ///< State at each sample's stamp.
};

/// Simulates an IMU on the built-in trajectory.
ImuSimulation SimulateImu(const ImuSimOptions& options);

/// The true preintegrated deltas (rotation, velocity, position) between two true states.
struct TrueDeltas {
  Eigen::Quaterniond rotation;  ///< R_i^T R_j.
  Eigen::Vector3d velocity;     ///< R_i^T (v_j - v_i - g dt), m/s.
  Eigen::Vector3d position;     ///< R_i^T (p_j - p_i - v_i dt - 1/2 g dt^2), m.
};
/// Deltas of the motion from state i to state j under gravity g_world.
TrueDeltas DeltasBetween(const core::NavState& i, const core::NavState& j,
                         const Eigen::Vector3d& g_world);

}  // namespace fieldslam::test
