#include "factors/relative_pose_factor.hpp"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "factors/pose_manifold.hpp"
#include "factors/pose_prior_factor.hpp"
#include "test/support/jacobian_check.hpp"
#include "test/support/random_states.hpp"

namespace fieldslam::factors {
namespace {

TEST(RelativePoseFactor, ZeroAtTheTruth) {
  std::mt19937 rng(5);
  const core::SE3 T_w_a = test::RandomPose(rng), T_w_b = test::RandomPose(rng);
  std::unique_ptr<ceres::CostFunction> cost(
      RelativePoseFactor::Create(T_w_a.Inverse() * T_w_b, core::Matrix6d::Identity() * 3.0));
  double a[7], b[7];
  PackPose(T_w_a, a);
  PackPose(T_w_b, b);
  for (int i = 3; i < 7; ++i) b[i] = -b[i];  // the other hemisphere is the same rotation
  core::Vector6d r;
  const double* params[] = {a, b};
  ASSERT_TRUE(cost->Evaluate(params, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-12);
}

TEST(RelativePoseFactor, JacobiansMatchNumericAtRandomPoints) {
  std::mt19937 rng(13);
  const PoseManifold manifold;
  for (int trial = 0; trial < 8; ++trial) {
    core::Matrix6d S = core::Matrix6d::Identity();
    S.diagonal() << 10, 20, 30, 100, 200, 300;
    S(0, 4) = 5.0;
    std::unique_ptr<ceres::CostFunction> cost(RelativePoseFactor::Create(test::RandomPose(rng), S));
    double a[7], b[7];
    PackPose(test::RandomPose(rng), a);
    PackPose(test::RandomPose(rng), b);
    EXPECT_TRUE(test::CheckJacobians(*cost, {a, b}, {&manifold, &manifold})) << "trial " << trial;
  }
}

TEST(RelativePoseFactor, ChainWithPriorRecoversTheTruth) {
  std::mt19937 rng(17);
  std::vector<core::SE3> truth = {test::RandomPose(rng)};
  for (int k = 1; k < 5; ++k) {
    truth.push_back(truth.back() * core::ExpSE3((core::Vector6d() << test::RandomVector(rng, 1.0),
                                                 test::RandomVector(rng, 0.3))
                                                    .finished()));
  }
  std::vector<std::array<double, 7>> poses(truth.size());
  ceres::Problem problem;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const core::SE3 start =
        truth[k] * core::ExpSE3((core::Vector6d() << test::RandomVector(rng, 0.3),
                                 test::RandomVector(rng, 0.1))
                                    .finished());
    PackPose(start, poses[k].data());
    problem.AddParameterBlock(poses[k].data(), 7, new PoseManifold);
  }
  problem.AddResidualBlock(PosePriorFactor::Create(truth[0], core::Matrix6d::Identity()), nullptr,
                           poses[0].data());
  for (std::size_t k = 1; k < truth.size(); ++k) {
    problem.AddResidualBlock(
        RelativePoseFactor::Create(truth[k - 1].Inverse() * truth[k], core::Matrix6d::Identity()),
        nullptr, poses[k - 1].data(), poses[k].data());
  }
  ceres::Solver::Options options;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const core::SE3 T = UnpackPose(poses[k].data());
    EXPECT_LT((T.translation - truth[k].translation).norm(), 1e-6) << k;
    EXPECT_LT(core::AngleOf(T.rotation.conjugate() * truth[k].rotation), 1e-6) << k;
  }
}

}  // namespace
}  // namespace fieldslam::factors
