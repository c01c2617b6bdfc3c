#include "factors/pose_prior_factor.hpp"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "factors/pose_manifold.hpp"
#include "test/support/jacobian_check.hpp"
#include "test/support/random_states.hpp"

namespace fieldslam::factors {
namespace {

core::Matrix6d RandomSqrtInformation(std::mt19937& rng) {
  core::Matrix6d S = core::Matrix6d::Zero();
  std::uniform_real_distribution<double> u(-0.5, 0.5), d(1.0, 10.0);
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) S(r, c) = r == c ? d(rng) : u(rng);
  }
  return S;
}

TEST(PosePriorFactor, ResidualIsTheManifoldDifference) {
  std::mt19937 rng(3);
  const core::SE3 prior = test::RandomPose(rng);
  const core::SE3 pose =
      prior * core::ExpSE3((core::Vector6d() << 0.1, -0.2, 0.3, 0.05, 0.1, -0.2).finished());
  const core::Matrix6d S = RandomSqrtInformation(rng);
  std::unique_ptr<ceres::CostFunction> cost(PosePriorFactor::Create(prior, S));
  double x[7], x0[7];
  PackPose(pose, x);
  PackPose(prior, x0);
  core::Vector6d r, dx;
  const double* params[] = {x};
  ASSERT_TRUE(cost->Evaluate(params, r.data(), nullptr));
  PoseManifold().Minus(x, x0, dx.data());
  EXPECT_TRUE(r.isApprox(S * dx, 1e-12));
}

TEST(PosePriorFactor, JacobiansMatchNumericAtRandomPoints) {
  std::mt19937 rng(11);
  const PoseManifold manifold;
  for (int trial = 0; trial < 8; ++trial) {
    std::unique_ptr<ceres::CostFunction> cost(
        PosePriorFactor::Create(test::RandomPose(rng), RandomSqrtInformation(rng)));
    double x[7];
    PackPose(test::RandomPose(rng), x);
    EXPECT_TRUE(test::CheckJacobians(*cost, {x}, {&manifold})) << "trial " << trial;
  }
}

}  // namespace
}  // namespace fieldslam::factors
