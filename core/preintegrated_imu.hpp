#pragma once
/// A preintegrated IMU measurement between keyframes i and j: the measurement for the graph that
/// frontends/imu produces and factors/imu_factor.hpp consumes (Forster et al., "On-Manifold
/// Preintegration for Real-Time Visual-Inertial Odometry", T-RO 2017, sec. V-VI).
///
/// Frames: body = IMU frame; world = ENU, gravity `gravity_world`. With R_i = R_world_body(t_i)
/// and the biases held at `bias_lin`, the deltas are (Forster eq. 33)
///   delta_rotation = R_i^T R_j,
///   delta_velocity = R_i^T (v_j - v_i - g dt),
///   delta_position = R_i^T (p_j - p_i - v_i dt - 1/2 g dt^2),
/// and for another bias b = bias_lin + db they are corrected to first order (eq. 44). Quaternions
/// are Eigen's (storage x, y, z, w). The value type lives in core because it crosses from a
/// frontend to the factors (DESIGN.md: measurements for the graph are core value types).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/se3.hpp"
#include "core/state.hpp"
#include "core/time.hpp"

namespace fieldslam::core {

/// Gyroscope and accelerometer biases of an IMU.
struct ImuBias {
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< b_g, rad/s.
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< b_a, m/s^2.
};

/// The preintegrated deltas, their bias Jacobians and covariance over [start_ns, end_ns].
struct PreintegratedImu {
  using Matrix15d = Eigen::Matrix<double, 15, 15>;

  Timestamp start_ns = 0;  ///< Stamp of keyframe i, ns.
  Timestamp end_ns = 0;    ///< Stamp of keyframe j (end of the integrated time), ns.
  double dt_s = 0.0;       ///< Integrated duration, s.

  Eigen::Quaterniond delta_rotation = Eigen::Quaterniond::Identity();  ///< dR_ij at bias_lin.
  Eigen::Vector3d delta_velocity = Eigen::Vector3d::Zero();            ///< dv_ij at bias_lin, m/s.
  Eigen::Vector3d delta_position = Eigen::Vector3d::Zero();            ///< dp_ij at bias_lin, m.
  ImuBias bias_lin;  ///< Biases the deltas were integrated with (linearization point).

  Eigen::Matrix3d J_dR_bg = Eigen::Matrix3d::Zero();  ///< d Log(dR) / d b_g, s.
  Eigen::Matrix3d J_dv_bg = Eigen::Matrix3d::Zero();  ///< d dv / d b_g, m/s per rad/s.
  Eigen::Matrix3d J_dv_ba = Eigen::Matrix3d::Zero();  ///< d dv / d b_a, s.
  Eigen::Matrix3d J_dp_bg = Eigen::Matrix3d::Zero();  ///< d dp / d b_g, m per rad/s.
  Eigen::Matrix3d J_dp_ba = Eigen::Matrix3d::Zero();  ///< d dp / d b_a, s^2.

  /// Covariance of [dphi (rad), dv (m/s), dp (m), b_g drift (rad/s), b_a drift (m/s^2)]; the
  /// first 9x9 block is propagated from white noise (Forster eq. 63), the bias blocks are the
  /// random walk over dt_s. Cross terms between the two parts are neglected (as in the paper).
  Matrix15d covariance = Matrix15d::Zero();
  Eigen::Vector3d gravity_world = Eigen::Vector3d(0.0, 0.0, -9.81);  ///< g in world, m/s^2.

  int num_samples = 0;  ///< IMU samples integrated.
  int num_skipped = 0;  ///< Samples skipped (non-finite, non-increasing stamps).
  int num_gaps = 0;     ///< Sample gaps longer than the configured limit (bridged, reported).

  /// dR corrected to the gyro bias b_g: dR Exp(J_dR_bg (b_g - bias_lin.gyro)).
  Eigen::Quaterniond CorrectedDeltaRotation(const Eigen::Vector3d& b_g) const {
    return delta_rotation * ExpSO3(J_dR_bg * (b_g - bias_lin.gyro));
  }
  /// dv corrected to first order in the bias change, m/s.
  Eigen::Vector3d CorrectedDeltaVelocity(const ImuBias& b) const {
    return delta_velocity + J_dv_bg * (b.gyro - bias_lin.gyro) +
           J_dv_ba * (b.accel - bias_lin.accel);
  }
  /// dp corrected to first order in the bias change, m.
  Eigen::Vector3d CorrectedDeltaPosition(const ImuBias& b) const {
    return delta_position + J_dp_bg * (b.gyro - bias_lin.gyro) +
           J_dp_ba * (b.accel - bias_lin.accel);
  }
  /// The state at end_ns predicted from the state at start_ns (its biases are used and kept).
  NavState Predict(const NavState& state_i) const {
    const ImuBias b{state_i.gyro_bias, state_i.accel_bias};
    const Eigen::Quaterniond& q_i = state_i.T_world_body.rotation;
    const Eigen::Vector3d& p_i = state_i.T_world_body.translation;
    NavState state_j = state_i;
    state_j.stamp_ns = end_ns;
    state_j.T_world_body.rotation = (q_i * CorrectedDeltaRotation(b.gyro)).normalized();
    state_j.T_world_body.translation = p_i + state_i.v_world * dt_s +
                                       0.5 * gravity_world * dt_s * dt_s +
                                       q_i * CorrectedDeltaPosition(b);
    state_j.v_world = state_i.v_world + gravity_world * dt_s + q_i * CorrectedDeltaVelocity(b);
    return state_j;
  }
};

}  // namespace fieldslam::core
