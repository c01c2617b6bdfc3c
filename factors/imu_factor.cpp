#include "factors/imu_factor.hpp"

#include <Eigen/Cholesky>

#include "core/error.hpp"
#include "core/se3.hpp"

namespace fieldslam::factors {

namespace {

using Matrix15x6 = Eigen::Matrix<double, 15, 6>;
using Matrix15x9 = Eigen::Matrix<double, 15, 9>;
using RowMatrix15x9 = Eigen::Matrix<double, 15, 9, Eigen::RowMajor>;

ImuFactor::Matrix15d SqrtInformationOf(const ImuFactor::Matrix15d& covariance) {
  const Eigen::LLT<ImuFactor::Matrix15d> llt(covariance);
  if (llt.info() != Eigen::Success || !covariance.allFinite()) {
    core::ThrowNumerical(
        "ImuFactor: preintegration covariance is not positive definite "
        "(zero noise densities or an empty interval?)");
  }
  return llt.matrixL().solve(ImuFactor::Matrix15d::Identity());
}

}  // namespace

ImuFactor::ImuFactor(const core::PreintegratedImu& measurement)
    : measurement_(measurement), sqrt_information_(SqrtInformationOf(measurement.covariance)) {}

bool ImuFactor::Evaluate(double const* const* parameters, double* residuals,
                         double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> p_i(parameters[0]);
  const Eigen::Map<const Eigen::Quaterniond> q_i(parameters[0] + 3);
  const Eigen::Map<const Eigen::Vector3d> v_i(parameters[1]);
  const Eigen::Map<const Eigen::Vector3d> bg_i(parameters[1] + 3);
  const Eigen::Map<const Eigen::Vector3d> ba_i(parameters[1] + 6);
  const Eigen::Map<const Eigen::Vector3d> p_j(parameters[2]);
  const Eigen::Map<const Eigen::Quaterniond> q_j(parameters[2] + 3);
  const Eigen::Map<const Eigen::Vector3d> v_j(parameters[3]);
  const Eigen::Map<const Eigen::Vector3d> bg_j(parameters[3] + 3);
  const Eigen::Map<const Eigen::Vector3d> ba_j(parameters[3] + 6);

  const core::PreintegratedImu& m = measurement_;
  const double dt = m.dt_s;
  const Eigen::Vector3d& g = m.gravity_world;
  const Eigen::Vector3d dbg = bg_i - m.bias_lin.gyro;
  const Eigen::Vector3d dba = ba_i - m.bias_lin.accel;
  const Eigen::Vector3d dphi_bias = m.J_dR_bg * dbg;
  const Eigen::Quaterniond dR_corrected = m.delta_rotation * core::ExpSO3(dphi_bias);
  const Eigen::Vector3d dv_corrected = m.delta_velocity + m.J_dv_bg * dbg + m.J_dv_ba * dba;
  const Eigen::Vector3d dp_corrected = m.delta_position + m.J_dp_bg * dbg + m.J_dp_ba * dba;

  const Eigen::Quaterniond q_i_n = q_i.normalized();
  const Eigen::Quaterniond q_j_n = q_j.normalized();
  const Eigen::Matrix3d R_i_T = q_i_n.toRotationMatrix().transpose();
  const Eigen::Quaterniond q_error = dR_corrected.conjugate() * q_i_n.conjugate() * q_j_n;
  const Eigen::Vector3d v_term = R_i_T * (v_j - v_i - g * dt);
  const Eigen::Vector3d p_term = R_i_T * (p_j - p_i - v_i * dt - 0.5 * g * dt * dt);

  Vector15d r;
  r.segment<3>(0) = core::LogSO3(q_error);
  r.segment<3>(3) = v_term - dv_corrected;
  r.segment<3>(6) = p_term - dp_corrected;
  r.segment<3>(9) = bg_j - bg_i;
  r.segment<3>(12) = ba_j - ba_i;
  Eigen::Map<Vector15d> residuals_out(residuals);
  residuals_out = sqrt_information_ * r;

  if (jacobians == nullptr) return true;
  const Eigen::Vector3d r_R = r.segment<3>(0);
  const Eigen::Matrix3d Jr_inv = core::RightJacobianInverseSO3(r_R);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();

  if (jacobians[0] != nullptr) {
    Matrix15x6 J = Matrix15x6::Zero();
    const Eigen::Matrix3d R_j_T_R_i = q_j_n.toRotationMatrix().transpose() * R_i_T.transpose();
    J.block<3, 3>(0, 3) = -Jr_inv * R_j_T_R_i;
    J.block<3, 3>(3, 3) = core::Hat(v_term);
    J.block<3, 3>(6, 0) = -R_i_T;
    J.block<3, 3>(6, 3) = core::Hat(p_term);
    Eigen::Map<PoseJacobian<15>> J_out(jacobians[0]);
    J_out = LiftPoseJacobian<15>(sqrt_information_ * J, q_i_n);
  }
  if (jacobians[1] != nullptr) {
    Matrix15x9 J = Matrix15x9::Zero();
    J.block<3, 3>(0, 3) = -Jr_inv * q_error.toRotationMatrix().transpose() *
                          core::RightJacobianSO3(dphi_bias) * m.J_dR_bg;
    J.block<3, 3>(3, 0) = -R_i_T;
    J.block<3, 3>(3, 3) = -m.J_dv_bg;
    J.block<3, 3>(3, 6) = -m.J_dv_ba;
    J.block<3, 3>(6, 0) = -R_i_T * dt;
    J.block<3, 3>(6, 3) = -m.J_dp_bg;
    J.block<3, 3>(6, 6) = -m.J_dp_ba;
    J.block<3, 3>(9, 3) = -I;
    J.block<3, 3>(12, 6) = -I;
    Eigen::Map<RowMatrix15x9> J_out(jacobians[1]);
    J_out = sqrt_information_ * J;
  }
  if (jacobians[2] != nullptr) {
    Matrix15x6 J = Matrix15x6::Zero();
    J.block<3, 3>(0, 3) = Jr_inv;
    J.block<3, 3>(6, 0) = R_i_T;
    Eigen::Map<PoseJacobian<15>> J_out(jacobians[2]);
    J_out = LiftPoseJacobian<15>(sqrt_information_ * J, q_j_n);
  }
  if (jacobians[3] != nullptr) {
    Matrix15x9 J = Matrix15x9::Zero();
    J.block<3, 3>(3, 0) = R_i_T;
    J.block<3, 3>(9, 3) = I;
    J.block<3, 3>(12, 6) = I;
    Eigen::Map<RowMatrix15x9> J_out(jacobians[3]);
    J_out = sqrt_information_ * J;
  }
  return true;
}

}  // namespace fieldslam::factors
