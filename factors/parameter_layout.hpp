#pragma once
/// The parameter layout every factor of fieldslam::factors uses; the backend builds on it.
///
///   pose block        7 doubles  [tx ty tz qx qy qz qw]  T_world_body (or T_body_camera for
///                                extrinsics): translation in m, then Eigen's quaternion storage
///                                order (x, y, z, w), unit norm. Manifold: PoseManifold, tangent
///                                6 = [dt (m, world), dphi (rad, body)] with
///                                t <- t + dt, q <- q * Exp(dphi).
///   speed-bias block  9 doubles  [vx vy vz  bgx bgy bgz  bax bay baz]: v_world (m/s), b_g
///                                (rad/s), b_a (m/s^2). Euclidean (no manifold).
///   inverse depth     1 double   rho = 1 / z of a landmark in its anchor camera, 1/m.
///
/// Analytic factors compute Jacobians in the tangent (J_r_dphi) and hand Ceres the ambient
/// Jacobian J_r_q = J_r_dphi * P^+ with P = d(q * Exp(dphi))/d dphi at 0 = 1/2 L(q)[:, 0:3] and
/// P^+ = 2 L(q)[:, 0:3]^T (L(q) is orthogonal for a unit q), so that Ceres' product with the
/// manifold's PlusJacobian gives back exactly J_r_dphi.

#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/se3.hpp"
#include "core/state.hpp"

namespace fieldslam::factors {

inline constexpr int kPoseSize = 7;         ///< Doubles of a pose block.
inline constexpr int kPoseTangentSize = 6;  ///< Tangent dimension of a pose block.
inline constexpr int kSpeedBiasSize = 9;    ///< Doubles of a speed-bias block.
/// Doubles of a stereo landmark block: anchor bearing (x/z, y/z) and inverse depth.
inline constexpr int kLandmarkSize = 3;

/// Row-major Jacobian of a residual of size R with respect to a pose block (ambient).
template <int R>
using PoseJacobian = Eigen::Matrix<double, R, kPoseSize, Eigen::RowMajor>;

/// Writes T into a pose block [t, q(x y z w)].
inline void PackPose(const core::SE3& T, double* block) {
  Eigen::Map<Eigen::Vector3d> t(block);
  Eigen::Map<Eigen::Vector4d> q(block + 3);
  t = T.translation;
  q = T.rotation.normalized().coeffs();
}

/// Reads a pose block into an SE3 (the quaternion is normalized).
inline core::SE3 UnpackPose(const double* block) {
  return core::SE3(Eigen::Quaterniond(Eigen::Map<const Eigen::Vector4d>(block + 3)),
                   Eigen::Map<const Eigen::Vector3d>(block));
}

/// Writes v_world, b_g, b_a of a state into a speed-bias block.
inline void PackSpeedBias(const core::NavState& s, double* block) {
  Eigen::Map<Eigen::Matrix<double, 9, 1>> values(block);
  values << s.v_world, s.gyro_bias, s.accel_bias;
}

/// The 4x3 derivative of q * Exp(dphi) with respect to dphi at 0, storage order (x, y, z, w).
inline Eigen::Matrix<double, 4, 3> QuaternionPlusJacobian(const Eigen::Quaterniond& q) {
  Eigen::Matrix<double, 4, 3> P;
  P << q.w(), -q.z(), q.y(),  //
      q.z(), q.w(), -q.x(),   //
      -q.y(), q.x(), q.w(),   //
      -q.x(), -q.y(), -q.z();
  return 0.5 * P;
}

/// Ambient Jacobian (R x 7) of a pose block from the tangent one (R x 6, [dt, dphi]).
template <int R>
PoseJacobian<R> LiftPoseJacobian(const Eigen::Matrix<double, R, 6>& J_tangent,
                                 const Eigen::Quaterniond& q) {
  PoseJacobian<R> J(J_tangent.rows(), kPoseSize);
  J.template leftCols<3>() = J_tangent.template leftCols<3>();
  J.template rightCols<4>() =
      J_tangent.template rightCols<3>() * (4.0 * QuaternionPlusJacobian(q).transpose());
  return J;
}

/// Log of a unit quaternion (rotation vector, rad) for scalars and ceres::Jet alike; the angle is
/// taken in [-pi, pi], so q and -q give the same result (like core::LogSO3).
template <typename T>
Eigen::Matrix<T, 3, 1> QuaternionLog(const Eigen::Quaternion<T>& q) {
  const T q_wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
  Eigen::Matrix<T, 3, 1> phi;
  ceres::QuaternionToAngleAxis(q_wxyz, phi.data());
  return phi;
}

}  // namespace fieldslam::factors
