#include "factors/stereo_reprojection_factor.hpp"

#include <ceres/sized_cost_function.h>

#include <memory>

#include "core/se3.hpp"

namespace fieldslam::factors {

namespace {

/// The residual of StereoReprojectionFactor with analytic Jacobians for both poses and the
/// landmark, taken in the pose manifold's tangent (world dt, right dphi) and lifted to the
/// ambient block (LiftPoseJacobian). The extrinsics' Jacobian, when asked for, comes from the
/// autodiff reference.
class StereoReprojectionCost final
    : public ceres::SizedCostFunction<3, kPoseSize, kPoseSize, kPoseSize, kLandmarkSize> {
 public:
  StereoReprojectionCost(const Eigen::Vector3d& observation, const StereoCamera& camera,
                         const Eigen::Matrix3d& sqrt_information)
      : observation_(observation),
        camera_(camera),
        sqrt_information_(sqrt_information),
        autodiff_(StereoReprojectionFactor::CreateAutoDiff(observation, camera, sqrt_information)) {
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (jacobians != nullptr && jacobians[2] != nullptr)
      return autodiff_->Evaluate(parameters, residuals, jacobians);
    const Eigen::Map<const Eigen::Vector3d> t_wa(parameters[0]);
    const Eigen::Map<const Eigen::Quaterniond> q_wa(parameters[0] + 3);
    const Eigen::Map<const Eigen::Vector3d> t_wt(parameters[1]);
    const Eigen::Map<const Eigen::Quaterniond> q_wt(parameters[1] + 3);
    const Eigen::Map<const Eigen::Vector3d> t_bc(parameters[2]);
    const Eigen::Map<const Eigen::Quaterniond> q_bc(parameters[2] + 3);
    const Eigen::Vector3d bearing(parameters[3][0], parameters[3][1], 1.0);
    const double rho = parameters[3][2];

    // The same chain as the templated residual, keeping the intermediate vectors.
    const Eigen::Matrix3d R_wa = q_wa.toRotationMatrix();
    const Eigen::Matrix3d R_tw = q_wt.toRotationMatrix().transpose();
    const Eigen::Matrix3d R_cb = q_bc.toRotationMatrix().transpose();
    const Eigen::Vector3d u = R_cb.transpose() * bearing + rho * t_bc;  // rho p in body a
    const Eigen::Vector3d g = R_tw * (R_wa * u + rho * (t_wa - t_wt));  // rho p in body t
    const Eigen::Vector3d h = R_cb * (g - rho * t_bc);                  // rho p in camera t
    if (rho < 0.0 || !(h.z() > 0.0)) return false;                      // behind a camera

    const double inv_z = 1.0 / h.z();
    const double x_right = h.x() - rho * camera_.baseline_m;
    const Eigen::Vector3d r(camera_.fx * h.x() * inv_z + camera_.cx - observation_(0),
                            camera_.fy * h.y() * inv_z + camera_.cy - observation_(1),
                            camera_.fx * x_right * inv_z + camera_.cx - observation_(2));
    Eigen::Map<Eigen::Vector3d> out(residuals);
    out = sqrt_information_ * r;
    if (jacobians == nullptr) return true;

    // d(pixels)/dh, whitened.
    Eigen::Matrix3d D;
    D << camera_.fx * inv_z, 0.0, -camera_.fx * h.x() * inv_z * inv_z,  //
        0.0, camera_.fy * inv_z, -camera_.fy * h.y() * inv_z * inv_z,   //
        camera_.fx * inv_z, 0.0, -camera_.fx * x_right * inv_z * inv_z;
    const Eigen::Matrix3d SD = sqrt_information_ * D;
    const Eigen::Matrix3d M = R_cb * R_tw;  // world -> camera t
    if (jacobians[0] != nullptr) {
      Eigen::Matrix<double, 3, 6> J;
      J.leftCols<3>() = rho * SD * M;
      J.rightCols<3>() = -SD * M * R_wa * core::Hat(u);
      Eigen::Map<PoseJacobian<3>> J_anchor(jacobians[0]);
      J_anchor = LiftPoseJacobian<3>(J, q_wa);
    }
    if (jacobians[1] != nullptr) {
      Eigen::Matrix<double, 3, 6> J;
      J.leftCols<3>() = -rho * SD * M;
      J.rightCols<3>() = SD * R_cb * core::Hat(g);
      Eigen::Map<PoseJacobian<3>> J_target(jacobians[1]);
      J_target = LiftPoseJacobian<3>(J, q_wt);
    }
    if (jacobians[3] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, kLandmarkSize, Eigen::RowMajor>> J_landmark(jacobians[3]);
      // h = M R_wa R_bc (b, 1) + rho (...): the bearing enters through the first two columns.
      J_landmark.leftCols<2>() = SD * (M * R_wa * R_cb.transpose()).leftCols<2>();
      const Eigen::Vector3d dh = M * (R_wa * t_bc + t_wa - t_wt) - R_cb * t_bc;
      Eigen::Vector3d dr = SD * dh;
      dr -= sqrt_information_.col(2) * (camera_.fx * camera_.baseline_m * inv_z);
      J_landmark.col(2) = dr;
    }
    return true;
  }

 private:
  const Eigen::Vector3d observation_;
  const StereoCamera camera_;
  const Eigen::Matrix3d sqrt_information_;
  const std::unique_ptr<ceres::CostFunction> autodiff_;
};

}  // namespace

ceres::CostFunction* StereoReprojectionFactor::Create(const Eigen::Vector3d& observation,
                                                      const StereoCamera& camera,
                                                      const Eigen::Matrix3d& sqrt_information) {
  return new StereoReprojectionCost(observation, camera, sqrt_information);
}

}  // namespace fieldslam::factors
