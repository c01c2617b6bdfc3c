#pragma once
/// The stereo reprojection factor of a landmark parametrized by inverse depth in its anchor
/// keyframe, observed by a rectified stereo pair in another (target) keyframe.
///
/// Parameters: pose_anchor (7, T_world_anchor), pose_target (7, T_world_target), extrinsics (7,
/// T_body_camera of the left camera; hold it constant with Problem::SetParameterBlockConstant
/// when calibrated), landmark (3: b_x, b_y, rho: the normalized bearing (x/z, y/z) and the
/// inverse depth rho = 1/z in the anchor's left camera, 1/m). All poses are [t q] with
/// quaternion storage (x, y, z, w), body = IMU frame.
///
/// The landmark is p_ca = (b_x, b_y, 1) / rho. The bearing is estimated, not fixed at the
/// anchor's observation: a fixed bearing counts the anchor's pixel noise as exact, and every
/// later observation of the landmark then carries that one error (correlated residuals the
/// window would take for independent ones). Multiplying by rho keeps points at infinity
/// (rho = 0) finite:
///   h = rho p_ct = R_cb R_tw [R_wa (R_bc (b, 1) + rho t_bc) + rho (t_wa - t_wt)] - rho R_cb t_bc
///                = R_ct_ca (b, 1) + rho t_ct_ca,   T_ct_ca = T_bc^-1 T_wt^-1 T_wa T_bc,
/// and the rectified pinhole stereo pair (right camera at +baseline along the left camera's x)
/// predicts u_l = fx h_x / h_z + cx, v = fy h_y / h_z + cy, u_r = fx (h_x - rho B) / h_z + cx.
///   r = S ([u_l, v, u_r] - measured),   S = sqrt_information (3x3, 1/pixel).
/// Evaluate fails (returns false) for a negative inverse depth or a point at or behind the target
/// camera. Create returns analytic Jacobians for the poses and the inverse depth (the window's
/// cost is dominated by these factors); the extrinsics' Jacobian, asked for only when the
/// extrinsics are estimated, comes from autodiff of the templated residual (CreateAutoDiff).
///
/// StereoAnchorFactor is the companion residual of the anchor keyframe's own observation: there
/// h = (b, 1), so (u_l, v, u_r) = (fx b_x + cx, fy b_y + cy, fx (b_x - rho B) + cx) depend on
/// the landmark alone.

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "factors/parameter_layout.hpp"

namespace fieldslam::factors {

/// Intrinsics of a rectified stereo pair (both cameras share them).
struct StereoCamera {
  double fx = 0.0;          ///< Focal length along x, pixels.
  double fy = 0.0;          ///< Focal length along y, pixels.
  double cx = 0.0;          ///< Principal point x, pixels.
  double cy = 0.0;          ///< Principal point y, pixels.
  double baseline_m = 0.0;  ///< Distance from the left to the right camera along x, m.
};

/// Residual of one stereo observation (u_l, v, u_r) of an inverse-depth landmark.
class StereoReprojectionFactor {
 public:
  StereoReprojectionFactor(const Eigen::Vector3d& observation, const StereoCamera& camera,
                           const Eigen::Matrix3d& sqrt_information)
      : observation_(observation), camera_(camera), sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* const pose_anchor_ptr, const T* const pose_target_ptr,
                  const T* const extrinsics_ptr, const T* const landmark_ptr,
                  T* residuals_ptr) const {
    using Vector3T = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Vector3T> t_wa(pose_anchor_ptr);
    const Eigen::Map<const Eigen::Quaternion<T>> q_wa(pose_anchor_ptr + 3);
    const Eigen::Map<const Vector3T> t_wt(pose_target_ptr);
    const Eigen::Map<const Eigen::Quaternion<T>> q_wt(pose_target_ptr + 3);
    const Eigen::Map<const Vector3T> t_bc(extrinsics_ptr);
    const Eigen::Map<const Eigen::Quaternion<T>> q_bc(extrinsics_ptr + 3);
    const T& rho = landmark_ptr[2];

    const Vector3T bearing(landmark_ptr[0], landmark_ptr[1], T(1.0));
    const Vector3T rho_p_body_a = q_bc * bearing + rho * t_bc;
    const Vector3T rho_p_world = q_wa * rho_p_body_a + rho * t_wa;
    const Vector3T rho_p_body_t = q_wt.conjugate() * (rho_p_world - rho * t_wt);
    const Vector3T h = q_bc.conjugate() * (rho_p_body_t - rho * t_bc);
    if (rho < T(0.0) || !(h.z() > T(0.0))) return false;  // behind a camera

    const T inv_z = T(1.0) / h.z();
    Eigen::Matrix<T, 3, 1> r;
    r(0) = T(camera_.fx) * h.x() * inv_z + T(camera_.cx) - T(observation_(0));
    r(1) = T(camera_.fy) * h.y() * inv_z + T(camera_.cy) - T(observation_(1));
    r(2) = T(camera_.fx) * (h.x() - rho * T(camera_.baseline_m)) * inv_z + T(camera_.cx) -
           T(observation_(2));
    Eigen::Map<Eigen::Matrix<T, 3, 1>> residuals(residuals_ptr);
    residuals = sqrt_information_.template cast<T>() * r;
    return true;
  }

  /// A new cost function (3 residuals; pose_anchor, pose_target, extrinsics, landmark) with
  /// analytic Jacobians, owned by the caller until handed to Problem::AddResidualBlock, which
  /// takes ownership by default. The anchor and target must be different parameter blocks.
  static ceres::CostFunction* Create(const Eigen::Vector3d& observation, const StereoCamera& camera,
                                     const Eigen::Matrix3d& sqrt_information);

  /// The same residual with every Jacobian by autodiff (the reference of the analytic one).
  static ceres::CostFunction* CreateAutoDiff(const Eigen::Vector3d& observation,
                                             const StereoCamera& camera,
                                             const Eigen::Matrix3d& sqrt_information) {
    return new ceres::AutoDiffCostFunction<StereoReprojectionFactor, 3, kPoseSize, kPoseSize,
                                           kPoseSize, kLandmarkSize>(
        new StereoReprojectionFactor(observation, camera, sqrt_information));
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const Eigen::Vector3d observation_;  ///< Measured (u_l, v, u_r), pixels.
  const StereoCamera camera_;
  const Eigen::Matrix3d sqrt_information_;
};

/// Residual of the anchor keyframe's own observation (u_l, v, u_r) of its landmark.
class StereoAnchorFactor {
 public:
  StereoAnchorFactor(const Eigen::Vector3d& observation, const StereoCamera& camera,
                     const Eigen::Matrix3d& sqrt_information)
      : observation_(observation), camera_(camera), sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* const landmark_ptr, T* residuals_ptr) const {
    const T& bx = landmark_ptr[0];
    const T& by = landmark_ptr[1];
    const T& rho = landmark_ptr[2];
    Eigen::Matrix<T, 3, 1> r;
    r(0) = T(camera_.fx) * bx + T(camera_.cx) - T(observation_(0));
    r(1) = T(camera_.fy) * by + T(camera_.cy) - T(observation_(1));
    r(2) = T(camera_.fx) * (bx - rho * T(camera_.baseline_m)) + T(camera_.cx) - T(observation_(2));
    Eigen::Map<Eigen::Matrix<T, 3, 1>> residuals(residuals_ptr);
    residuals = sqrt_information_.template cast<T>() * r;
    return true;
  }

  /// A new autodiff cost function (3 residuals; landmark); ownership as for the others.
  static ceres::CostFunction* Create(const Eigen::Vector3d& observation, const StereoCamera& camera,
                                     const Eigen::Matrix3d& sqrt_information) {
    return new ceres::AutoDiffCostFunction<StereoAnchorFactor, 3, kLandmarkSize>(
        new StereoAnchorFactor(observation, camera, sqrt_information));
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const Eigen::Vector3d observation_;  ///< Measured (u_l, v, u_r) in the anchor, pixels.
  const StereoCamera camera_;
  const Eigen::Matrix3d sqrt_information_;
};

}  // namespace fieldslam::factors
