#pragma once
/// The pose manifold of a 7-double pose block [tx ty tz qx qy qz qw]
/// (factors/parameter_layout.hpp).
///
/// Tangent 6 = [dt, dphi]: translation is perturbed in the world frame, rotation on the right
/// (in the body frame),
///   x [+] d = (t + dt, q * Exp(dphi)),   y [-] x = (t_y - t_x, Log(q_x^-1 q_y)),
/// which is the product of R^3 and Ceres' EigenQuaternionManifold, written out so the factors
/// can share its Jacobians (QuaternionPlusJacobian). Quaternions are Eigen's (x, y, z, w); Plus
/// normalizes its result. Ownership: Problem::AddParameterBlock / SetManifold take ownership of
/// the manifold by default; to share one instance, set Problem::Options::manifold_ownership to
/// DO_NOT_TAKE_OWNERSHIP and keep it alive for the problem's lifetime.

#include <ceres/manifold.h>

namespace fieldslam::factors {

/// [t, q] with t + dt and q * Exp(dphi).
class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  /// x_plus_delta = (t + dt, q * Exp(dphi)), normalized.
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  /// 7x6 row-major d Plus(x, delta) / d delta at delta = 0.
  bool PlusJacobian(const double* x, double* jacobian) const override;
  /// y_minus_x = (t_y - t_x, Log(q_x^-1 q_y)).
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  /// 6x7 row-major d Minus(y, x) / d y at y = x.
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace fieldslam::factors
