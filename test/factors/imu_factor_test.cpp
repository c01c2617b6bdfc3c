#include "factors/imu_factor.hpp"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <random>

#include "core/error.hpp"
#include "factors/pose_manifold.hpp"
#include "frontends/imu/imu_preintegrator.hpp"
#include "test/support/imu_simulator.hpp"
#include "test/support/jacobian_check.hpp"
#include "test/support/random_states.hpp"

namespace fieldslam::factors {
namespace {

using frontends::imu::ImuOptions;

struct Blocks {
  std::array<double, 7> pose_i, pose_j;
  std::array<double, 9> sb_i, sb_j;
  std::vector<double*> Pointers() {
    return {pose_i.data(), sb_i.data(), pose_j.data(), sb_j.data()};
  }
};

Blocks BlocksOf(const core::NavState& i, const core::NavState& j) {
  Blocks b;
  PackPose(i.T_world_body, b.pose_i.data());
  PackPose(j.T_world_body, b.pose_j.data());
  PackSpeedBias(i, b.sb_i.data());
  PackSpeedBias(j, b.sb_j.data());
  return b;
}

class ImuFactorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.gyro_noise_density = 1e-3;
    options_.accel_noise_density = 1e-2;
    options_.gyro_random_walk = 1e-4;
    options_.accel_random_walk = 1e-3;
    test::ImuSimOptions sim_options;
    sim_options.duration_s = 1.0;
    sim_options.bias.gyro = Eigen::Vector3d(0.01, -0.02, 0.015);
    sim_options.bias.accel = Eigen::Vector3d(0.1, -0.05, 0.08);
    sim_ = test::SimulateImu(sim_options);
    truth_i_ = sim_.truth.front();
    truth_j_ = sim_.truth.back();
  }

  core::PreintegratedImu Integrate(const core::ImuBias& bias) const {
    return frontends::imu::Preintegrate(sim_.samples, truth_i_.stamp_ns, truth_j_.stamp_ns, bias,
                                        options_);
  }

  ImuOptions options_;
  test::ImuSimulation sim_;
  core::NavState truth_i_, truth_j_;
};

TEST_F(ImuFactorTest, ResidualNearZeroAtTheTruth) {
  const core::ImuBias bias{truth_i_.gyro_bias, truth_i_.accel_bias};
  ImuFactor factor(Integrate(bias));
  Blocks b = BlocksOf(truth_i_, truth_j_);
  Eigen::Matrix<double, 15, 1> r;
  ASSERT_TRUE(factor.Evaluate(b.Pointers().data(), r.data(), nullptr));
  // Noise-free samples: only the discretization error remains, far below one sigma.
  EXPECT_LT(r.norm(), 0.05) << r.transpose();
}

TEST_F(ImuFactorTest, FirstOrderBiasCorrectionInTheResidual) {
  // Integrated at a wrong bias; the factor corrects to first order at the true bias.
  core::ImuBias wrong{truth_i_.gyro_bias + Eigen::Vector3d(2e-3, -1e-3, 1e-3),
                      truth_i_.accel_bias + Eigen::Vector3d(-0.02, 0.03, 0.01)};
  ImuFactor factor(Integrate(wrong));
  Blocks b = BlocksOf(truth_i_, truth_j_);
  Eigen::Matrix<double, 15, 1> r;
  ASSERT_TRUE(factor.Evaluate(b.Pointers().data(), r.data(), nullptr));
  EXPECT_LT(r.norm(), 0.1) << r.transpose();
}

TEST_F(ImuFactorTest, JacobiansMatchNumericAtRandomPoints) {
  std::mt19937 rng(31);
  const PoseManifold manifold;
  for (int trial = 0; trial < 6; ++trial) {
    core::ImuBias lin{truth_i_.gyro_bias + test::RandomVector(rng, 0.005),
                      truth_i_.accel_bias + test::RandomVector(rng, 0.05)};
    std::unique_ptr<ceres::CostFunction> cost(ImuFactor::Create(Integrate(lin)));
    core::NavState i = truth_i_, j = truth_j_;
    for (core::NavState* s : {&i, &j}) {
      s->T_world_body =
          s->T_world_body * core::ExpSE3((core::Vector6d() << test::RandomVector(rng, 0.5),
                                          test::RandomVector(rng, 0.3))
                                             .finished());
      s->v_world += test::RandomVector(rng, 0.3);
      s->gyro_bias += test::RandomVector(rng, 0.01);
      s->accel_bias += test::RandomVector(rng, 0.1);
    }
    Blocks b = BlocksOf(i, j);
    test::JacobianCheckOptions check;
    check.tolerance = 1e-6;
    EXPECT_TRUE(
        test::CheckJacobians(*cost, b.Pointers(), {&manifold, nullptr, &manifold, nullptr}, check))
        << "trial " << trial;
  }
}

TEST_F(ImuFactorTest, RecoversTheSecondStateWithTheFirstFixed) {
  const core::ImuBias bias{truth_i_.gyro_bias, truth_i_.accel_bias};
  core::NavState start_j = truth_j_;
  start_j.T_world_body.translation += Eigen::Vector3d(0.3, -0.2, 0.1);
  start_j.T_world_body.rotation =
      start_j.T_world_body.rotation * core::ExpSO3(Eigen::Vector3d(0.05, 0.1, -0.05));
  start_j.v_world += Eigen::Vector3d(0.2, 0.1, -0.1);
  Blocks b = BlocksOf(truth_i_, start_j);
  ceres::Problem problem;
  problem.AddParameterBlock(b.pose_i.data(), 7, new PoseManifold);
  problem.AddParameterBlock(b.pose_j.data(), 7, new PoseManifold);
  problem.AddResidualBlock(ImuFactor::Create(Integrate(bias)), nullptr, b.Pointers());
  problem.SetParameterBlockConstant(b.pose_i.data());
  problem.SetParameterBlockConstant(b.sb_i.data());
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const core::SE3 T_j = UnpackPose(b.pose_j.data());
  EXPECT_LT((T_j.translation - truth_j_.T_world_body.translation).norm(), 1e-3)
      << summary.BriefReport();
  EXPECT_LT(core::AngleOf(T_j.rotation.conjugate() * truth_j_.T_world_body.rotation), 1e-4);
  EXPECT_LT((Eigen::Map<Eigen::Vector3d>(b.sb_j.data()) - truth_j_.v_world).norm(), 1e-3);
}

TEST(ImuFactor, RejectsASingularCovariance) {
  core::PreintegratedImu empty;  // zero covariance
  EXPECT_THROW(ImuFactor factor(empty), core::Error);
}

}  // namespace
}  // namespace fieldslam::factors
