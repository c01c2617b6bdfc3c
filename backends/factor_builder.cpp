#include "backends/factor_builder.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "factors/euclidean_prior_factor.hpp"
#include "factors/gnss_alignment_factor.hpp"
#include "factors/imu_factor.hpp"
#include "factors/pose_prior_factor.hpp"
#include "factors/relative_pose_factor.hpp"

namespace fieldslam::backends {

namespace {

std::shared_ptr<ceres::LossFunction> LossOf(const WindowOptions& o) {
  if (o.gnss_loss == "huber") return std::make_shared<ceres::HuberLoss>(o.gnss_loss_scale);
  if (o.gnss_loss == "cauchy") return std::make_shared<ceres::CauchyLoss>(o.gnss_loss_scale);
  return nullptr;
}

BlockKey Pose(std::int64_t id) { return {BlockKind::kPose, id}; }
BlockKey SpeedBias(std::int64_t id) { return {BlockKind::kSpeedBias, id}; }
constexpr BlockKey kAlignment{BlockKind::kAlignment, 0};
constexpr BlockKey kTimeOffset{BlockKind::kTimeOffset, 0};

double YawOf(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

}  // namespace

Eigen::MatrixXd SqrtInformation(const Eigen::MatrixXd& information) {
  const Eigen::MatrixXd sym = 0.5 * (information + information.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(sym);
  Eigen::VectorXd s = es.eigenvalues();
  for (Eigen::Index i = 0; i < s.size(); ++i) s(i) = s(i) > 0.0 ? std::sqrt(s(i)) : 0.0;
  return s.asDiagonal() * es.eigenvectors().transpose();
}

WindowFactor MakeRelativePoseFactor(const core::RelativePoseConstraint& c, std::int64_t from_id,
                                    std::int64_t to_id) {
  WindowFactor f;
  const core::Matrix6d S = SqrtInformation(c.information);
  f.cost.reset(factors::RelativePoseFactor::Create(c.T_from_to, S));
  f.blocks = {Pose(from_id), Pose(to_id)};
  f.source = c.source;
  return f;
}

WindowFactor MakeImuFactor(const core::ImuConstraint& c, std::int64_t i, std::int64_t j) {
  WindowFactor f;
  f.cost.reset(factors::ImuFactor::Create(c.preintegrated));
  f.blocks = {Pose(i), SpeedBias(i), Pose(j), SpeedBias(j)};
  f.source = c.source;
  return f;
}

WindowFactor MakePositionFactor(const core::PositionConstraint& c, const PositionBracket& bracket,
                                bool yaw_only, const WindowOptions& options) {
  WindowFactor f;
  const Eigen::Matrix3d S = c.covariance.llt().matrixL().solve(Eigen::Matrix3d::Identity());
  if (bracket.b) {
    const double tau_a_s = static_cast<double>(c.stamp_ns - bracket.a_ns) * 1e-9;
    const double interval_s = static_cast<double>(bracket.b_ns - bracket.a_ns) * 1e-9;
    if (yaw_only)
      f.cost.reset(factors::GnssInterpolatedFactor<factors::kYawAlignmentSize>::Create(
          c.p_geo, c.p_body_antenna, S, tau_a_s, interval_s));
    else
      f.cost.reset(factors::GnssInterpolatedFactor<factors::kFullAlignmentSize>::Create(
          c.p_geo, c.p_body_antenna, S, tau_a_s, interval_s));
    f.blocks = {Pose(bracket.a), Pose(*bracket.b), kAlignment, kTimeOffset};
  } else {
    if (yaw_only)
      f.cost.reset(factors::GnssAtPoseFactor<factors::kYawAlignmentSize>::Create(
          c.p_geo, c.p_body_antenna, S));
    else
      f.cost.reset(factors::GnssAtPoseFactor<factors::kFullAlignmentSize>::Create(
          c.p_geo, c.p_body_antenna, S));
    f.blocks = {Pose(bracket.a), kAlignment};
  }
  f.loss = LossOf(options);
  f.source = c.source;
  return f;
}

WindowFactor MakePosePrior(std::int64_t id, const core::SE3& T_world_body,
                           const core::Matrix6d& information) {
  WindowFactor f;
  f.cost.reset(factors::PosePriorFactor::Create(T_world_body, SqrtInformation(information)));
  f.blocks = {Pose(id)};
  f.source = "prior";
  return f;
}

WindowFactor MakeSpeedBiasPrior(std::int64_t id, const core::NavState& state,
                                const Eigen::Matrix<double, 9, 1>& sigmas) {
  Eigen::Matrix<double, 9, 1> x;
  x << state.v_world, state.gyro_bias, state.accel_bias;
  Eigen::Matrix<double, 9, 9, Eigen::RowMajor> S =
      Eigen::Matrix<double, 9, 9, Eigen::RowMajor>::Zero();
  for (int i = 0; i < 9; ++i) S(i, i) = 1.0 / sigmas(i);
  WindowFactor f;
  f.cost = std::make_shared<factors::EuclideanPriorFactor<9>>(x, S);
  f.blocks = {SpeedBias(id)};
  f.source = "prior";
  return f;
}

WindowFactor MakeTimeOffsetPrior(double offset_s, double sigma_s) {
  WindowFactor f;
  f.cost = std::make_shared<factors::EuclideanPriorFactor<1>>(
      Eigen::Matrix<double, 1, 1>(offset_s), Eigen::Matrix<double, 1, 1>(1.0 / sigma_s));
  f.blocks = {kTimeOffset};
  f.source = "prior";
  return f;
}

WindowFactor MakeAlignmentPrior(const frontends::GeoAlignment& a, double translation_sigma_m,
                                double rotation_sigma_rad) {
  WindowFactor f;
  f.blocks = {kAlignment};
  f.source = "prior";
  if (a.yaw_only) {
    Eigen::Matrix<double, 4, 1> x;
    const std::vector<double> v = AlignmentValues(a);
    x << v[0], v[1], v[2], v[3];
    Eigen::Matrix<double, 4, 4, Eigen::RowMajor> S =
        Eigen::Matrix<double, 4, 4, Eigen::RowMajor>::Zero();
    S.diagonal() << Eigen::Vector3d::Constant(1.0 / translation_sigma_m), 1.0 / rotation_sigma_rad;
    f.cost = std::make_shared<factors::EuclideanPriorFactor<4>>(x, S);
  } else {
    core::Matrix6d S = core::Matrix6d::Zero();
    S.diagonal() << Eigen::Vector3d::Constant(1.0 / translation_sigma_m),
        Eigen::Vector3d::Constant(1.0 / rotation_sigma_rad);
    f.cost.reset(factors::PosePriorFactor::Create(a.T_geo_world, S));
  }
  return f;
}

std::vector<double> AlignmentValues(const frontends::GeoAlignment& a) {
  const Eigen::Vector3d& t = a.T_geo_world.translation;
  if (a.yaw_only) return {t.x(), t.y(), t.z(), YawOf(a.T_geo_world.rotation)};
  const Eigen::Quaterniond q = a.T_geo_world.rotation.normalized();
  return {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
}

core::SE3 AlignmentFromValues(const std::vector<double>& v) {
  const Eigen::Vector3d t(v[0], v[1], v[2]);
  if (v.size() == 4)
    return core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitZ())), t);
  return core::SE3(Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized(), t);
}

}  // namespace fieldslam::backends
