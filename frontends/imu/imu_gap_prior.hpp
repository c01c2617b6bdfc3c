#pragma once
/// What the IMU frontend hands the graph where it has no samples to preintegrate: across a gap
/// longer than ImuOptions::max_gap_s (a USB hiccup, a clock fault) the keyframes on either side
/// are linked by a motion prior written as a preintegrated interval, so that the IMU factor
/// carries it and the speed and bias blocks stay connected through the gap.
///
/// Over T = t_j - t_i the prior is constant velocity and attitude with white acceleration and
/// angular rate of densities q_a, q_g (ImuOptions::gap_accel_noise_density,
/// gap_gyro_noise_density), written in the body frame of i with R_i the newest attitude estimate
/// (the residuals of factors/imu_factor.hpp then reduce to R_i^T (v_j - v_i), Log(R_i^T R_j), ...):
///   dR = I,   dv = R_i^T g_up T,   dp = 1/2 R_i^T g_up T^2,   g_up = (0, 0, |g|),
///   Cov(dphi) = q_g^2 T I,   Cov(dv) = q_a^2 T I,   Cov(dv, dp) = q_a^2 T^2 / 2 I,
///   Cov(dp) = q_a^2 T^3 / 3 I   (integrated white acceleration, positive definite for T > 0),
/// the biases' blocks their random walk over T, and the bias Jacobians zero: the deltas measure
/// nothing of the biases, which only carry over the gap with their grown uncertainty.

#include "core/preintegrated_imu.hpp"
#include "frontends/imu/imu_options.hpp"

namespace fieldslam::frontends::imu {

/// The gap motion prior over [start_ns, end_ns] (end after start) at `bias`, from the attitude
/// `R_world_body_start` estimated at start_ns.
core::PreintegratedImu GapMotionPrior(core::Timestamp start_ns, core::Timestamp end_ns,
                                      const Eigen::Quaterniond& R_world_body_start,
                                      const core::ImuBias& bias, const ImuOptions& options);

/// True when the interval's covariance has a Cholesky factor (what the IMU factor needs).
bool HasPositiveDefiniteCovariance(const core::PreintegratedImu& m);

/// Adds the continuous-time white-noise covariance of the interval (q_g^2 T, q_a^2 T,
/// q_a^2 T^3 / 3 on the diagonal, the IMU's own densities) to its white-noise block: the
/// discrete propagation of one long step has rank 6 of 9 (one input drives nine deltas), and
/// this is the spread within the step it leaves out.
void AddWithinStepNoise(core::PreintegratedImu& m, const ImuOptions& options);

}  // namespace fieldslam::frontends::imu
