#pragma once
/// The IMU factor between keyframes i and j: a preintegrated IMU measurement (Forster et al.,
/// "On-Manifold Preintegration for Real-Time Visual-Inertial Odometry", T-RO 2017, eq. 45).
///
/// Parameters (factors/parameter_layout.hpp): pose_i [t q] (7), speed_bias_i [v b_g b_a] (9),
/// pose_j (7), speed_bias_j (9). Frames: T_world_body with body = IMU, v in world, world gravity
/// g = measurement.gravity_world. Quaternions Eigen (x, y, z, w).
///
/// With db_g = b_g,i - b_lin,g and db_a = b_a,i - b_lin,a, the measurement corrected to first
/// order in the bias (eq. 44) is dR~ = dR Exp(J_dR_bg db_g), dv~ = dv + J_dv_bg db_g +
/// J_dv_ba db_a, dp~ likewise, and the 15-vector residual, ordered like the covariance,
///   r_R  = Log(dR~^T R_i^T R_j)
///   r_v  = R_i^T (v_j - v_i - g dt) - dv~
///   r_p  = R_i^T (p_j - p_i - v_i dt - 1/2 g dt^2) - dp~
///   r_bg = b_g,j - b_g,i,    r_ba = b_a,j - b_a,i          (bias random walk)
/// is whitened by sqrt_information S = L^-1 (L the lower Cholesky factor of the covariance, so
/// S^T S = covariance^-1). Jacobians
/// are analytic, in the tangent [dt, dphi] of the poses (eq. 46 and Forster's supplementary
/// material), e.g. d r_R / d dphi_i = -J_r^-1(r_R) R_j^T R_i, d r_R / d dphi_j = J_r^-1(r_R),
/// d r_R / d b_g,i = -J_r^-1(r_R) Exp(r_R)^T J_r(J_dR_bg db_g) J_dR_bg, and lifted to the ambient
/// quaternion (factors/parameter_layout.hpp: LiftPoseJacobian).
///
/// The factor keeps its measurement by value and never re-integrates: the first-order correction
/// holds near b_lin; when the bias estimate moves beyond the thresholds the backend re-integrates
/// (frontends::imu::ImuPreintegrator::Reintegrate) and replaces the residual block.

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "core/preintegrated_imu.hpp"
#include "factors/parameter_layout.hpp"

namespace fieldslam::factors {

/// Residual of one preintegrated IMU measurement between two keyframes.
class ImuFactor final
    : public ceres::SizedCostFunction<15, kPoseSize, kSpeedBiasSize, kPoseSize, kSpeedBiasSize> {
 public:
  using Vector15d = Eigen::Matrix<double, 15, 1>;
  using Matrix15d = Eigen::Matrix<double, 15, 15>;

  /// Takes a copy of the measurement; throws kNumerical when its covariance is not positive
  /// definite.
  explicit ImuFactor(const core::PreintegratedImu& measurement);

  /// A new factor owned by the caller (the sliding window keeps it in a shared_ptr and builds its
  /// problems with DO_NOT_TAKE_OWNERSHIP; a default ceres::Problem would take ownership).
  static ceres::CostFunction* Create(const core::PreintegratedImu& measurement) {
    return new ImuFactor(measurement);
  }

  /// parameters: pose_i, speed_bias_i, pose_j, speed_bias_j; jacobians row-major, ambient.
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  /// The measurement the factor was built from.
  const core::PreintegratedImu& measurement() const { return measurement_; }
  /// Lower-triangular S with S^T S = covariance^-1.
  const Matrix15d& sqrt_information() const { return sqrt_information_; }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const core::PreintegratedImu measurement_;
  const Matrix15d sqrt_information_;
};

}  // namespace fieldslam::factors
