#include "backends/pose_graph.hpp"

#include <Eigen/Cholesky>
#include <memory>

#include "backends/factor_builder.hpp"
#include "factors/parameter_layout.hpp"
#include "factors/pose_manifold.hpp"
#include "factors/relative_pose_factor.hpp"

namespace fieldslam::backends {

namespace {

WindowFactor Edge(std::int64_t a, std::int64_t b, const core::SE3& T_a_b,
                  const core::Matrix6d& information) {
  core::RelativePoseConstraint c;
  c.T_from_to = T_a_b;
  c.information = information;
  c.source = "summary";
  return MakeRelativePoseFactor(c, a, b);
}

}  // namespace

std::optional<core::Matrix6d> RelativePoseCovariance(const double* pose_a, const double* pose_b,
                                                     const Eigen::Matrix<double, 12, 12>& joint) {
  const core::SE3 T_a_b = factors::UnpackPose(pose_a).Inverse() * factors::UnpackPose(pose_b);
  // The relative-pose residual with unit information is the tangent error of the relative pose;
  // its Jacobian in the blocks' tangent spaces maps the joint covariance onto it.
  const std::unique_ptr<ceres::CostFunction> unit(
      factors::RelativePoseFactor::Create(T_a_b, core::Matrix6d::Identity()));
  using Jacobian = Eigen::Matrix<double, 6, 7, Eigen::RowMajor>;
  Jacobian ja, jb;
  double* jacobians[2] = {ja.data(), jb.data()};
  const double* values[2] = {pose_a, pose_b};
  Eigen::Matrix<double, 6, 1> r;
  if (!unit->Evaluate(values, r.data(), jacobians)) return std::nullopt;
  const factors::PoseManifold manifold;
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> pa, pb;
  if (!manifold.PlusJacobian(pose_a, pa.data()) || !manifold.PlusJacobian(pose_b, pb.data()))
    return std::nullopt;
  Eigen::Matrix<double, 6, 12> J;
  J << ja * pa, jb * pb;
  core::Matrix6d S = J * joint * J.transpose();
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LLT<core::Matrix6d> llt(S);
  if (!S.allFinite() || llt.info() != Eigen::Success) return std::nullopt;
  return S;
}

std::optional<WindowFactor> SummarizeRelativePose(std::int64_t a, const double* pose_a,
                                                  std::int64_t b, const double* pose_b,
                                                  const Eigen::Matrix<double, 12, 12>& joint) {
  const std::optional<core::Matrix6d> S = RelativePoseCovariance(pose_a, pose_b, joint);
  if (!S) return std::nullopt;
  const core::SE3 T_a_b = factors::UnpackPose(pose_a).Inverse() * factors::UnpackPose(pose_b);
  const core::Matrix6d information = S->llt().solve(core::Matrix6d::Identity());
  if (!information.allFinite()) return std::nullopt;
  return Edge(a, b, T_a_b, 0.5 * (information + information.transpose()));
}

WindowFactor FixedRelativePose(std::int64_t a, const core::SE3& T_world_a, std::int64_t b,
                               const core::SE3& T_world_b, double sigma_m, double sigma_rad) {
  core::Matrix6d information = core::Matrix6d::Zero();
  information.topLeftCorner<3, 3>().diagonal().setConstant(1.0 / (sigma_m * sigma_m));
  information.bottomRightCorner<3, 3>().diagonal().setConstant(1.0 / (sigma_rad * sigma_rad));
  return Edge(a, b, T_world_a.Inverse() * T_world_b, information);
}

}  // namespace fieldslam::backends
