#pragma once
/// A 6-DoF relative-pose factor between poses a and b (LiDAR registration, loop closure, visual
/// odometry), the shape of ceres-solver's examples/slam/pose_graph_3d.
///
/// Parameters: pose_a, pose_b (7 each, [t q], T_world_a and T_world_b, quaternion storage
/// (x, y, z, w)). Measurement: T_a_b (maps points of b into a). With the estimate
/// T_a_b^ = T_world_a^-1 T_world_b, i.e. t_ab^ = R_a^T (t_b - t_a), q_ab^ = q_a^-1 q_b,
///   r = S [t_ab^ - t_ab; Log(q_ab^-1 q_ab^)],
/// the error in translation (m, frame a) and rotation on the right of R_ab (rad, frame b).
/// S = sqrt_information: a square root of the 6x6 information matrix of that error, ordered
/// [translation, rotation] (a registration Hessian in this tangent is used directly: S = chol).

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/se3.hpp"
#include "factors/parameter_layout.hpp"

namespace fieldslam::factors {

/// Residual of a measured relative pose T_a_b.
class RelativePoseFactor {
 public:
  RelativePoseFactor(const core::SE3& T_a_b_measured, const core::Matrix6d& sqrt_information)
      : T_a_b_measured_(T_a_b_measured), sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* const pose_a_ptr, const T* const pose_b_ptr, T* residuals_ptr) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_a(pose_a_ptr);
    const Eigen::Map<const Eigen::Quaternion<T>> q_a(pose_a_ptr + 3);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_b(pose_b_ptr);
    const Eigen::Map<const Eigen::Quaternion<T>> q_b(pose_b_ptr + 3);

    const Eigen::Quaternion<T> q_a_inv = q_a.conjugate();
    const Eigen::Quaternion<T> q_ab_estimated = q_a_inv * q_b;
    const Eigen::Matrix<T, 3, 1> t_ab_estimated = q_a_inv * (t_b - t_a);
    const Eigen::Quaternion<T> q_delta =
        T_a_b_measured_.rotation.conjugate().template cast<T>() * q_ab_estimated;

    Eigen::Matrix<T, 6, 1> r;
    r.template head<3>() = t_ab_estimated - T_a_b_measured_.translation.template cast<T>();
    r.template tail<3>() = QuaternionLog(q_delta);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> residuals(residuals_ptr);
    residuals = sqrt_information_.template cast<T>() * r;
    return true;
  }

  /// A new autodiff cost function (6 residuals; pose_a, pose_b), owned by the caller. The
  /// sliding window keeps it in a shared_ptr (WindowFactor) and builds its problems with
  /// DO_NOT_TAKE_OWNERSHIP, so Ceres never deletes it; a caller adding it to a default
  /// ceres::Problem hands ownership to that problem instead.
  static ceres::CostFunction* Create(const core::SE3& T_a_b_measured,
                                     const core::Matrix6d& sqrt_information) {
    return new ceres::AutoDiffCostFunction<RelativePoseFactor, 6, kPoseSize, kPoseSize>(
        new RelativePoseFactor(T_a_b_measured, sqrt_information));
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const core::SE3 T_a_b_measured_;
  const core::Matrix6d sqrt_information_;
};

}  // namespace fieldslam::factors
