// The GNSS factors the estimator adds (factors/gnss_alignment_factor.hpp): the interpolated
// form between two keyframes (with the clock offset block) and the one-pose form, each with
// the full [t q] and the yaw-only [t yaw] alignment; residuals at the truth and by hand, and
// every Jacobian through test/support's checker.
#include "factors/gnss_alignment_factor.hpp"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "factors/pose_manifold.hpp"
#include "test/support/jacobian_check.hpp"
#include "test/support/random_states.hpp"

namespace fieldslam::factors {
namespace {

const Eigen::Vector3d kLeverArm(0.2, -0.1, 0.8);  // antenna above and ahead of the body, m

Eigen::Matrix3d RandomSqrtInformation(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.3, 0.3), d(2.0, 20.0);
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int r = 0; r < 3; ++r)
    for (int c = r; c < 3; ++c) S(r, c) = r == c ? d(rng) : u(rng);
  return S;
}

/// T_geo_world as a full [t q] block.
void PackFull(const core::SE3& T, double* a) { PackPose(T, a); }

/// (Rz(yaw), t) as a yaw block [tx ty tz yaw] and as an SE3.
core::SE3 PackYaw(double yaw, const Eigen::Vector3d& t, double* a) {
  a[0] = t.x();
  a[1] = t.y();
  a[2] = t.z();
  a[3] = yaw;
  return core::SE3(Eigen::Matrix3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), t);
}

/// The antenna position the interpolated form predicts in the world, by hand.
Eigen::Vector3d Interpolated(const core::SE3& a, const core::SE3& b, double s) {
  return (1.0 - s) * (a * kLeverArm) + s * (b * kLeverArm);
}

Eigen::Vector3d Evaluate(const ceres::CostFunction& cost, const std::vector<const double*>& p) {
  Eigen::Vector3d r;
  EXPECT_TRUE(cost.Evaluate(p.data(), r.data(), nullptr));
  return r;
}

TEST(GnssInterpolatedFactor, ZeroAtTheTruthAndTheHandResidualElsewhere) {
  std::mt19937 rng(31);
  const core::SE3 Ta = test::RandomPose(rng), Tb = test::RandomPose(rng);
  const core::SE3 T_geo_world = test::RandomPose(rng, 50.0);
  const double tau_a = 0.03, interval = 0.1, dt_true = 0.02;
  const double s = (tau_a + dt_true) / interval;
  const Eigen::Vector3d p_geo = T_geo_world * Interpolated(Ta, Tb, s);
  const Eigen::Matrix3d S = RandomSqrtInformation(rng);
  std::unique_ptr<ceres::CostFunction> cost(
      GnssInterpolatedFactor<kFullAlignmentSize>::Create(p_geo, kLeverArm, S, tau_a, interval));
  double a[7], b[7], align[7], dt[1] = {dt_true};
  PackPose(Ta, a);
  PackPose(Tb, b);
  PackFull(T_geo_world, align);
  EXPECT_LT(Evaluate(*cost, {a, b, align, dt}).norm(), 1e-9);
  // Another clock offset moves the interpolation point: r = S (A p_world(s') - p_geo).
  dt[0] = -0.01;
  const double s2 = (tau_a + dt[0]) / interval;
  const Eigen::Vector3d expected = S * (T_geo_world * Interpolated(Ta, Tb, s2) - p_geo);
  EXPECT_LT((Evaluate(*cost, {a, b, align, dt}) - expected).norm(), 1e-9);
  // Outside the interval it extrapolates along the same line.
  dt[0] = 0.12;
  const double s3 = (tau_a + dt[0]) / interval;
  ASSERT_GT(s3, 1.0);
  const Eigen::Vector3d extrapolated = S * (T_geo_world * Interpolated(Ta, Tb, s3) - p_geo);
  EXPECT_LT((Evaluate(*cost, {a, b, align, dt}) - extrapolated).norm(), 1e-9);
}

TEST(GnssInterpolatedFactor, TheYawFormIsTheFullFormWithARotationAboutZ) {
  std::mt19937 rng(37);
  const core::SE3 Ta = test::RandomPose(rng), Tb = test::RandomPose(rng);
  double a[7], b[7], yaw_block[4], full_block[7], dt[1] = {0.004};
  PackPose(Ta, a);
  PackPose(Tb, b);
  const core::SE3 T = PackYaw(0.8, Eigen::Vector3d(10.0, -3.0, 2.0), yaw_block);
  PackFull(T, full_block);
  const Eigen::Vector3d p_geo = test::RandomVector(rng, 20.0);
  const Eigen::Matrix3d S = RandomSqrtInformation(rng);
  std::unique_ptr<ceres::CostFunction> yaw(
      GnssInterpolatedFactor<kYawAlignmentSize>::Create(p_geo, kLeverArm, S, 0.05, 0.1));
  std::unique_ptr<ceres::CostFunction> full(
      GnssInterpolatedFactor<kFullAlignmentSize>::Create(p_geo, kLeverArm, S, 0.05, 0.1));
  EXPECT_LT(
      (Evaluate(*yaw, {a, b, yaw_block, dt}) - Evaluate(*full, {a, b, full_block, dt})).norm(),
      1e-9);
}

TEST(GnssInterpolatedFactor, JacobiansMatchNumericAtRandomPoints) {
  std::mt19937 rng(41);
  const PoseManifold pose;
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Matrix3d S = RandomSqrtInformation(rng);
    const Eigen::Vector3d p_geo = test::RandomVector(rng, 30.0);
    std::uniform_real_distribution<double> u(0.0, 0.2);
    const double interval = 0.05 + u(rng), tau_a = u(rng);
    double a[7], b[7], dt[1] = {u(rng) - 0.1};
    PackPose(test::RandomPose(rng), a);
    PackPose(test::RandomPose(rng), b);

    double full_block[7];
    PackFull(test::RandomPose(rng, 20.0), full_block);
    std::unique_ptr<ceres::CostFunction> full(
        GnssInterpolatedFactor<kFullAlignmentSize>::Create(p_geo, kLeverArm, S, tau_a, interval));
    EXPECT_TRUE(test::CheckJacobians(*full, {a, b, full_block, dt}, {&pose, &pose, &pose, nullptr}))
        << "full alignment, trial " << trial;

    double yaw_block[4];
    PackYaw(u(rng) * 30.0 - 3.0, test::RandomVector(rng, 20.0), yaw_block);
    std::unique_ptr<ceres::CostFunction> yaw(
        GnssInterpolatedFactor<kYawAlignmentSize>::Create(p_geo, kLeverArm, S, tau_a, interval));
    EXPECT_TRUE(test::CheckJacobians(*yaw, {a, b, yaw_block, dt}, {&pose, &pose, nullptr, nullptr}))
        << "yaw alignment, trial " << trial;
  }
}

TEST(GnssAtPoseFactor, ZeroAtTheTruthWithTheLeverArm) {
  std::mt19937 rng(43);
  const core::SE3 T = test::RandomPose(rng);
  double x[7], yaw_block[4], full_block[7];
  PackPose(T, x);
  const core::SE3 A = PackYaw(-2.0, Eigen::Vector3d(1.0, 2.0, 3.0), yaw_block);
  PackFull(A, full_block);
  const Eigen::Vector3d p_geo = A * (T * kLeverArm);
  const Eigen::Matrix3d S = RandomSqrtInformation(rng);
  std::unique_ptr<ceres::CostFunction> yaw(
      GnssAtPoseFactor<kYawAlignmentSize>::Create(p_geo, kLeverArm, S));
  std::unique_ptr<ceres::CostFunction> full(
      GnssAtPoseFactor<kFullAlignmentSize>::Create(p_geo, kLeverArm, S));
  EXPECT_LT(Evaluate(*yaw, {x, yaw_block}).norm(), 1e-9);
  EXPECT_LT(Evaluate(*full, {x, full_block}).norm(), 1e-9);
  // Without the lever arm the body origin would be off by R_geo_world R_world_body l.
  std::unique_ptr<ceres::CostFunction> no_arm(GnssAtPoseFactor<kFullAlignmentSize>::Create(
      p_geo, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()));
  EXPECT_NEAR(Evaluate(*no_arm, {x, full_block}).norm(), kLeverArm.norm(), 1e-9);
}

TEST(GnssAtPoseFactor, JacobiansMatchNumericAtRandomPoints) {
  std::mt19937 rng(47);
  const PoseManifold pose;
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Matrix3d S = RandomSqrtInformation(rng);
    const Eigen::Vector3d p_geo = test::RandomVector(rng, 30.0);
    double x[7], full_block[7], yaw_block[4];
    PackPose(test::RandomPose(rng), x);
    PackFull(test::RandomPose(rng, 20.0), full_block);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    PackYaw(u(rng), test::RandomVector(rng, 20.0), yaw_block);
    std::unique_ptr<ceres::CostFunction> full(
        GnssAtPoseFactor<kFullAlignmentSize>::Create(p_geo, kLeverArm, S));
    std::unique_ptr<ceres::CostFunction> yaw(
        GnssAtPoseFactor<kYawAlignmentSize>::Create(p_geo, kLeverArm, S));
    EXPECT_TRUE(test::CheckJacobians(*full, {x, full_block}, {&pose, &pose}))
        << "full alignment, trial " << trial;
    EXPECT_TRUE(test::CheckJacobians(*yaw, {x, yaw_block}, {&pose, nullptr}))
        << "yaw alignment, trial " << trial;
  }
}

}  // namespace
}  // namespace fieldslam::factors
