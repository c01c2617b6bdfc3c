#pragma once
/// SO(3) and SE(3) on Eigen: exponential and logarithm, Jacobians, interpolation, averaging.
///
/// Conventions: `T_a_b` maps points from frame b into frame a (p_a = T_a_b * p_b). Quaternions
/// are Eigen's (storage x, y, z, w). The tangent of SE(3) is ordered (rho, phi): translation
/// part first, rotation part second, with Exp(xi) = [Exp(phi), J_l(phi) rho; 0, 1].
/// Right Jacobian: Exp(phi + dphi) ~= Exp(phi) Exp(J_r(phi) dphi) (Forster et al. 2017, eq. 8;
/// Barfoot, "State Estimation for Robotics", sec. 7.1.5).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace fieldslam::core {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Skew-symmetric matrix [w]x with [w]x v = w x v.
Eigen::Matrix3d Hat(const Eigen::Vector3d& w);
/// Inverse of Hat: the vector of a skew-symmetric matrix.
Eigen::Vector3d Vee(const Eigen::Matrix3d& W);

/// Rotation of the rotation vector `phi` (axis * angle, rad).
Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& phi);
/// Rotation vector (rad) of a unit quaternion, angle in [0, pi].
Eigen::Vector3d LogSO3(const Eigen::Quaterniond& q);
/// Right Jacobian J_r(phi) of SO(3).
Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& phi);
/// Inverse of the right Jacobian of SO(3).
Eigen::Matrix3d RightJacobianInverseSO3(const Eigen::Vector3d& phi);
/// Left Jacobian J_l(phi) = J_r(-phi) of SO(3).
Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& phi);
/// Inverse of the left Jacobian of SO(3).
Eigen::Matrix3d LeftJacobianInverseSO3(const Eigen::Vector3d& phi);
/// Rotation angle (rad, in [0, pi]) of a quaternion, robust near 0 and pi.
double AngleOf(const Eigen::Quaterniond& q);

/// A rigid transform: unit quaternion and translation. Named by its frames at use (T_a_b).
struct SE3 {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  ///< R_a_b.
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();         ///< Origin of b in a, m.

  SE3() = default;
  SE3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t);
  /// From a rotation matrix (orthonormalized) and a translation.
  SE3(const Eigen::Matrix3d& R, const Eigen::Vector3d& t);
  /// From a 4x4 homogeneous matrix (rotation part orthonormalized).
  static SE3 FromMatrix(const Eigen::Matrix4d& T);
  static SE3 Identity() { return SE3(); }

  /// 4x4 homogeneous matrix.
  Eigen::Matrix4d Matrix() const;
  /// 3x4 [R | t], the KITTI row layout.
  Eigen::Matrix<double, 3, 4> Matrix3x4() const;
  /// The inverse transform (T_b_a from T_a_b).
  SE3 Inverse() const;
  /// Composition: (T_a_b * T_b_c) = T_a_c.
  SE3 operator*(const SE3& other) const;
  /// Maps a point: p_a = T_a_b * p_b.
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const;
  /// Adjoint matrix Ad(T) on the (rho, phi) tangent: T Exp(xi) T^-1 = Exp(Ad(T) xi).
  Matrix6d Adjoint() const;
};

/// SE(3) exponential of xi = (rho, phi).
SE3 ExpSE3(const Vector6d& xi);
/// SE(3) logarithm, (rho, phi).
Vector6d LogSE3(const SE3& T);

/// Geodesic interpolation between a (s = 0) and b (s = 1): a * Exp(s * Log(a^-1 b)) on SO(3)
/// with linear interpolation of translation (the usual choice for trajectory resampling).
SE3 Interpolate(const SE3& a, const SE3& b, double s);
/// Evenly spaced poses (at least two) interpolated piecewise geodesically at s in [0, 1]
/// (clamped): knots.front() at 0, knots.back() at 1.
SE3 InterpolateKnots(const std::vector<SE3>& knots, double s);

/// Rotation average of quaternions minimising the chordal distance (the principal eigenvector
/// of sum q q^T, Markley et al. 2007), optionally weighted. Throws kInvalidArgument when empty.
Eigen::Quaterniond AverageRotations(const std::vector<Eigen::Quaterniond>& rotations,
                                    const std::vector<double>& weights = {});
/// Average of poses: chordal rotation average and arithmetic mean translation.
SE3 AveragePoses(const std::vector<SE3>& poses, const std::vector<double>& weights = {});

}  // namespace fieldslam::core
