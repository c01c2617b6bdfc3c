#include "core/se3.hpp"

#include <gtest/gtest.h>

#include <random>

namespace fieldslam::core {
namespace {

Eigen::Vector3d RandomVec(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

TEST(SO3, ExpLogRoundTrip) {
  std::mt19937 rng(1);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d phi = RandomVec(rng, 1.7);
    EXPECT_LT((LogSO3(ExpSO3(phi)) - phi).norm(), 1e-10);
  }
  const Eigen::Vector3d tiny(1e-12, -2e-12, 3e-12);
  EXPECT_LT((LogSO3(ExpSO3(tiny)) - tiny).norm(), 1e-20);
  EXPECT_NEAR(AngleOf(ExpSO3(Eigen::Vector3d(0, 0, 3.0))), 3.0, 1e-12);
}

TEST(SO3, ExpMatchesAngleAxis) {
  const Eigen::Vector3d phi(0.3, -0.2, 0.9);
  const Eigen::AngleAxisd aa(phi.norm(), phi.normalized());
  EXPECT_TRUE(ExpSO3(phi).toRotationMatrix().isApprox(aa.toRotationMatrix(), 1e-12));
  EXPECT_TRUE(Hat(phi) * Eigen::Vector3d(1, 2, 3) == phi.cross(Eigen::Vector3d(1, 2, 3)));
  EXPECT_EQ(Vee(Hat(phi)), phi);
}

TEST(SO3, RightJacobianMatchesNumericDerivative) {
  std::mt19937 rng(2);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d phi = RandomVec(rng, 1.5);
    const Eigen::Matrix3d Jr = RightJacobianSO3(phi);
    Eigen::Matrix3d numeric;
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d(k) = h;
      // Exp(phi)^-1 Exp(phi + d) = Exp(Jr d)
      numeric.col(k) = (LogSO3(ExpSO3(phi).conjugate() * ExpSO3(phi + d)) -
                        LogSO3(ExpSO3(phi).conjugate() * ExpSO3(phi - d))) /
                       (2 * h);
    }
    EXPECT_LT((numeric - Jr).norm(), 1e-7);
    EXPECT_LT((RightJacobianInverseSO3(phi) * Jr - Eigen::Matrix3d::Identity()).norm(), 1e-10);
    EXPECT_LT(
        (LeftJacobianInverseSO3(phi) * LeftJacobianSO3(phi) - Eigen::Matrix3d::Identity()).norm(),
        1e-10);
  }
}

TEST(SE3, ComposeInverseAndMatrix) {
  std::mt19937 rng(3);
  const SE3 a(ExpSO3(RandomVec(rng, 2)), RandomVec(rng, 10));
  const SE3 b(ExpSO3(RandomVec(rng, 2)), RandomVec(rng, 10));
  const Eigen::Vector3d p = RandomVec(rng, 5);
  EXPECT_LT(((a * b) * p - a * (b * p)).norm(), 1e-12);
  EXPECT_LT(((a * a.Inverse()).Matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
  EXPECT_LT(((a * b).Matrix() - a.Matrix() * b.Matrix()).norm(), 1e-12);
  EXPECT_LT((SE3::FromMatrix(a.Matrix()).Matrix() - a.Matrix()).norm(), 1e-12);
}

TEST(SE3, ExpLogAndAdjoint) {
  std::mt19937 rng(4);
  for (int i = 0; i < 50; ++i) {
    Vector6d xi;
    xi << RandomVec(rng, 5), RandomVec(rng, 1.5);
    EXPECT_LT((LogSE3(ExpSE3(xi)) - xi).norm(), 1e-9);
    const SE3 T(ExpSO3(RandomVec(rng, 2)), RandomVec(rng, 3));
    Vector6d eta;
    eta << RandomVec(rng, 0.5), RandomVec(rng, 0.5);
    const SE3 lhs = T * ExpSE3(eta) * T.Inverse();
    const SE3 rhs = ExpSE3(T.Adjoint() * eta);
    EXPECT_LT((lhs.Matrix() - rhs.Matrix()).norm(), 1e-9);
  }
}

TEST(SE3, InterpolateEndpointsAndMidpoint) {
  const SE3 a(ExpSO3(Eigen::Vector3d(0, 0, 0.2)), Eigen::Vector3d(0, 0, 0));
  const SE3 b(ExpSO3(Eigen::Vector3d(0, 0, 1.0)), Eigen::Vector3d(2, 0, 0));
  EXPECT_LT((Interpolate(a, b, 0).Matrix() - a.Matrix()).norm(), 1e-12);
  EXPECT_LT((Interpolate(a, b, 1).Matrix() - b.Matrix()).norm(), 1e-12);
  const SE3 m = Interpolate(a, b, 0.5);
  EXPECT_NEAR(LogSO3(m.rotation).z(), 0.6, 1e-12);
  EXPECT_NEAR(m.translation.x(), 1.0, 1e-12);
}

TEST(SE3, AveragesRotationsAndPoses) {
  const Eigen::Quaterniond q0 = ExpSO3(Eigen::Vector3d(0.1, 0, 0));
  const Eigen::Quaterniond q1 = ExpSO3(Eigen::Vector3d(-0.1, 0, 0));
  Eigen::Quaterniond q1_flipped = q1;
  q1_flipped.coeffs() *= -1;  // the same rotation from the other hemisphere
  const Eigen::Quaterniond avg = AverageRotations({q0, q1_flipped});
  EXPECT_LT(AngleOf(avg), 1e-9);
  const SE3 p = AveragePoses({SE3(q0, Eigen::Vector3d(1, 0, 0)), SE3(q1, Eigen::Vector3d(3, 0, 0))},
                             {1.0, 1.0});
  EXPECT_NEAR(p.translation.x(), 2.0, 1e-12);
  EXPECT_THROW(AverageRotations({}), std::exception);
  EXPECT_THROW(AveragePoses({SE3()}, {0.0}), std::exception);
}

TEST(SE3, RotationMatrixIsOrthonormalized) {
  Eigen::Matrix3d R = ExpSO3(Eigen::Vector3d(0.2, 0.3, -0.4)).toRotationMatrix();
  R(0, 0) += 1e-4;  // a text file's rounding
  const SE3 T(R, Eigen::Vector3d::Zero());
  const Eigen::Matrix3d Rn = T.rotation.toRotationMatrix();
  EXPECT_LT((Rn * Rn.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((Rn - R).norm(), 1e-3);
}

}  // namespace
}  // namespace fieldslam::core
