#pragma once
/// Options of the IMU frontend: noise densities, gravity, re-integration and initialization.
///
/// Noise densities are continuous-time (Kalibr / EuRoC sensor.yaml convention): a white-noise
/// density sigma (unit/sqrt(Hz)) becomes a per-sample standard deviation sigma / sqrt(dt), and a
/// random-walk density sigma_w drifts a bias by sigma_w * sqrt(dt) over dt. The YAML section of
/// these options is `imu:` (configs/euroc.yaml); keys equal the field names.

#include "core/config.hpp"

namespace fieldslam::frontends::imu {

/// Everything the IMU preintegrator and the initializers are tuned by.
struct ImuOptions {
  double gyro_noise_density = 1.6968e-4;  ///< sigma_g, rad/s/sqrt(Hz).
  double accel_noise_density = 2.0e-3;    ///< sigma_a, m/s^2/sqrt(Hz).
  double gyro_random_walk = 1.9393e-5;    ///< sigma_bg, rad/s^2/sqrt(Hz).
  double accel_random_walk = 3.0e-3;      ///< sigma_ba, m/s^3/sqrt(Hz).
  double gravity_magnitude = 9.81;        ///< |g|, m/s^2; world gravity is (0, 0, -|g|).

  double reintegration_gyro_bias_threshold = 1e-2;  ///< |b_g - b_lin| to re-integrate, rad/s.
  double reintegration_accel_bias_threshold = 0.2;  ///< |b_a - b_lin| to re-integrate, m/s^2.
  double max_sample_gap_s = 0.05;  ///< Longer gaps between samples are bridged and reported, s.
  double max_gap_s = 0.5;          ///< Longer gaps end the IMU interval (not bridged), s.
  double gap_accel_noise_density = 1.0;  ///< Acceleration across a gap, m/s^2/sqrt(Hz).
  double gap_yaw_noise_density = 0.3;    ///< Rate about "up" across a gap, rad/s/sqrt(Hz).
  double gap_tilt_noise_density = 0.02;  ///< Roll and pitch rate across a gap, rad/s/sqrt(Hz).

  double static_init_window_s = 1.0;       ///< Length of the still window used, s.
  int static_init_min_samples = 50;        ///< Fewer samples in the window fail, count.
  double static_init_max_gyro_std = 0.01;  ///< Per-axis gyro std above this is motion, rad/s.
  double static_init_max_accel_std = 0.1;  ///< Per-axis accel std above this is motion, m/s^2.

  int motion_init_min_keyframes = 4;           ///< Keyframes needed by the motion init, count.
  double motion_init_gravity_tolerance = 0.1;  ///< Allowed | |g_est| / |g| - 1 |, fraction.
  bool motion_init_estimate_gyro_bias = true;  ///< Solve b_g from rotations before gravity.
  double motion_init_max_residual_rms = 0.03;  ///< Worse fits fail (scale error?), m/s.

  void Visit(core::ConfigVisitor& v) {
    v.Field("gyro_noise_density", gyro_noise_density,
            core::Spec("rad/s/sqrt(Hz)", "gyroscope white-noise density").Min(0.0));
    v.Field("accel_noise_density", accel_noise_density,
            core::Spec("m/s^2/sqrt(Hz)", "accelerometer white-noise density").Min(0.0));
    v.Field("gyro_random_walk", gyro_random_walk,
            core::Spec("rad/s^2/sqrt(Hz)", "gyroscope bias random-walk density").Min(0.0));
    v.Field("accel_random_walk", accel_random_walk,
            core::Spec("m/s^3/sqrt(Hz)", "accelerometer bias random-walk density").Min(0.0));
    v.Field(
        "gravity_magnitude", gravity_magnitude,
        core::Spec("m/s^2", "magnitude of gravity; world gravity is (0, 0, -g)").Range(9.7, 9.9));
    v.Field("reintegration_gyro_bias_threshold", reintegration_gyro_bias_threshold,
            core::Spec("rad/s", "re-integrate when the gyro bias estimate moves farther").Min(0.0));
    v.Field(
        "reintegration_accel_bias_threshold", reintegration_accel_bias_threshold,
        core::Spec("m/s^2", "re-integrate when the accel bias estimate moves farther").Min(0.0));
    v.Field("max_sample_gap_s", max_sample_gap_s,
            core::Spec("s", "sample gaps longer than this are bridged and reported").Min(0.0));
    v.Field("max_gap_s", max_gap_s,
            core::Spec("s",
                       "a gap between samples longer than this ends the IMU interval: the "
                       "keyframes across it get the gap motion prior instead, and "
                       "preintegration restarts at the first keyframe after the samples return")
                .Min(0.0));
    v.Field("gap_accel_noise_density", gap_accel_noise_density,
            core::Spec("m/s^2/sqrt(Hz)",
                       "white acceleration of the constant-velocity prior across an IMU gap")
                .Min(1e-6));
    v.Field("gap_yaw_noise_density", gap_yaw_noise_density,
            core::Spec("rad/s/sqrt(Hz)",
                       "white angular rate about the vertical (heading) of the prior across an "
                       "IMU gap")
                .Min(1e-6));
    v.Field("gap_tilt_noise_density", gap_tilt_noise_density,
            core::Spec("rad/s/sqrt(Hz)",
                       "white roll and pitch rate of the prior across an IMU gap (tilt is held "
                       "tighter: without the IMU nothing may see gravity)")
                .Min(1e-6));
    v.Field("static_init_window_s", static_init_window_s,
            core::Spec("s", "length of the still window of the static initialization").Min(0.0));
    v.Field("static_init_min_samples", static_init_min_samples,
            core::Spec("", "minimum samples in the still window").Min(2));
    v.Field("static_init_max_gyro_std", static_init_max_gyro_std,
            core::Spec("rad/s", "per-axis gyro standard deviation above which it is not still")
                .Min(0.0));
    v.Field("static_init_max_accel_std", static_init_max_accel_std,
            core::Spec("m/s^2", "per-axis accel standard deviation above which it is not still")
                .Min(0.0));
    v.Field("motion_init_min_keyframes", motion_init_min_keyframes,
            core::Spec("", "keyframes needed by the motion-based initialization").Min(3));
    v.Field("motion_init_gravity_tolerance", motion_init_gravity_tolerance,
            core::Spec("", "allowed relative error of the unconstrained gravity magnitude")
                .Range(0.0, 1.0));
    v.Field("motion_init_estimate_gyro_bias", motion_init_estimate_gyro_bias,
            core::Spec("", "estimate the gyro bias from keyframe rotations first"));
    v.Field("motion_init_max_residual_rms", motion_init_max_residual_rms,
            core::Spec("m/s", "largest RMS of the gravity/velocity system rows (divided by dt)")
                .Min(0.0));
  }
};

}  // namespace fieldslam::frontends::imu
