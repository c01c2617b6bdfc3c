#pragma once
/// Motion-based initialization: gravity, keyframe velocities (and the gyro bias) from the first
/// keyframes' relative poses and the preintegrated IMU between them.
///
/// The poses T_odom_body(k) come from a metric odometry (stereo or LiDAR) in an arbitrary frame
/// `odom`, body = IMU frame. With R_k, p_k known, the preintegration equations (Forster et al.
/// 2017, eq. 33) are linear in the velocities v_k and gravity g (both in odom):
///   v_k dt + 1/2 g dt^2       = p_{k+1} - p_k - R_k dp_k,
///   v_{k+1} - v_k - g dt      = R_k dv_k.
/// 1. (optional) gyro bias: minimise sum |Log(dR_k(b_g)^T R_k^T R_{k+1})|^2 to first order in b_g
///    (the VINS-Mono gyro calibration, Qin et al. 2018, sec. V-B1).
/// 2. Solve the linear system above by least squares; |g| checks the result.
/// 3. Refine on the sphere |g| = gravity_magnitude: g = |g| g^ + B w with B a basis of the
///    tangent of g^, re-solving for (v, w) a few times (VINS-Mono sec. V-B3). The RMS of the final
///    rows (each divided by dt) checks that poses and IMU agree (a wrong odometry scale fails).
/// The accel bias is kept at the preintegration's linearization value (weakly observable here).

#include <string>
#include <vector>

#include "core/preintegrated_imu.hpp"
#include "core/se3.hpp"
#include "frontends/imu/imu_options.hpp"

namespace fieldslam::frontends::imu {

/// What a motion-based initialization found, with its diagnostics.
struct MotionInitResult {
  bool success = false;  ///< True when the solution is consistent with |g|.
  std::string reason;    ///< Why it failed (empty on success).
  Eigen::Vector3d gravity_odom = Eigen::Vector3d::Zero();  ///< g in the odometry frame, m/s^2.
  std::vector<Eigen::Vector3d> velocities_odom;            ///< v_k of each keyframe in odom, m/s.
  Eigen::Quaterniond R_world_odom = Eigen::Quaterniond::Identity();  ///< Aligns g to -e_z.
  core::ImuBias bias;                       ///< b_g estimated (or kept), b_a kept.
  double unconstrained_gravity_norm = 0.0;  ///< |g| of step 2, m/s^2.
  double residual_rms = 0.0;                ///< RMS of the final linear system, m and m/s.
};

/// Gravity and velocity from keyframe poses and the IMU between them.
class MotionInitializer {
 public:
  explicit MotionInitializer(const ImuOptions& options) : options_(options) {}

  /// `T_odom_body` holds N keyframe poses, `imu` the N - 1 measurements between consecutive
  /// keyframes (imu[k] from keyframe k to k + 1). Throws kInvalidArgument when the sizes differ.
  MotionInitResult Initialize(const std::vector<core::SE3>& T_odom_body,
                              const std::vector<core::PreintegratedImu>& imu) const;

 private:
  ImuOptions options_;
};

}  // namespace fieldslam::frontends::imu
