#include "factors/marginalization_prior.hpp"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <random>

#include "core/error.hpp"
#include "factors/pose_manifold.hpp"
#include "factors/pose_prior_factor.hpp"
#include "factors/relative_pose_factor.hpp"
#include "test/support/jacobian_check.hpp"
#include "test/support/random_states.hpp"

namespace fieldslam::factors {
namespace {

core::SE3 Perturbed(const core::SE3& T, std::mt19937& rng, double t_scale, double r_scale) {
  return T * core::SE3(core::ExpSO3(test::RandomVector(rng, r_scale)),
                       test::RandomVector(rng, t_scale));
}

TEST(MarginalizationPrior, JacobiansMatchNumericAtRandomPoints) {
  std::mt19937 rng(61);
  const PoseManifold manifold;
  for (int trial = 0; trial < 6; ++trial) {
    LinearizedPrior prior;
    PriorBlock pose_block;
    pose_block.type = BlockType::kPose;
    pose_block.x0.resize(7);
    PackPose(test::RandomPose(rng), pose_block.x0.data());
    PriorBlock speed_bias;
    speed_bias.x0.resize(9);
    Eigen::Map<Eigen::VectorXd>(speed_bias.x0.data(), 9).setRandom();
    prior.blocks = {pose_block, speed_bias};
    prior.J = Eigen::MatrixXd::Random(15, 15) * 10.0;
    prior.r0 = Eigen::VectorXd::Random(15);
    std::unique_ptr<ceres::CostFunction> cost(MarginalizationPrior::Create(prior));

    std::array<double, 7> pose;
    PackPose(Perturbed(UnpackPose(pose_block.x0.data()), rng, 0.5, trial < 3 ? 0.3 : 1.5),
             pose.data());
    std::array<double, 9> sb;
    for (int i = 0; i < 9; ++i) sb[i] = speed_bias.x0[i] + 0.1 * (i - 4);
    EXPECT_TRUE(test::CheckJacobians(*cost, {pose.data(), sb.data()}, {&manifold, nullptr}))
        << "trial " << trial;
  }
}

TEST(MarginalizationPrior, ResidualAtTheLinearizationPointIsR0) {
  LinearizedPrior prior;
  PriorBlock block;
  block.x0 = {1.0, 2.0};
  prior.blocks = {block};
  prior.J = Eigen::MatrixXd::Identity(2, 2);
  prior.r0 = Eigen::Vector2d(0.5, -0.5);
  MarginalizationPrior cost(prior);
  double x[2] = {1.0, 2.0};
  const double* params[] = {x};
  Eigen::Vector2d r;
  ASSERT_TRUE(cost.Evaluate(params, r.data(), nullptr));
  EXPECT_TRUE(r.isApprox(prior.r0));
}

TEST(MarginalizeSchur, MatchesTheSchurComplementAndRejectsBadSizes) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(8, 5);
  const Eigen::MatrixXd H = A.transpose() * A + Eigen::MatrixXd::Identity(5, 5);
  const Eigen::VectorXd b = Eigen::VectorXd::Random(5);
  PriorBlock kept;
  kept.x0 = {0.0, 0.0, 0.0};
  const LinearizedPrior prior = MarginalizeSchur(H, b, 2, {kept});
  const Eigen::MatrixXd H_star = H.bottomRightCorner(3, 3) - H.bottomLeftCorner(3, 2) *
                                                                 H.topLeftCorner(2, 2).inverse() *
                                                                 H.topRightCorner(2, 3);
  const Eigen::VectorXd b_star =
      b.tail(3) - H.bottomLeftCorner(3, 2) * H.topLeftCorner(2, 2).inverse() * b.head(2);
  EXPECT_TRUE((prior.J.transpose() * prior.J).isApprox(H_star, 1e-10));
  EXPECT_TRUE((prior.J.transpose() * prior.r0).isApprox(b_star, 1e-10));
  EXPECT_EQ(prior.num_dropped, 0);
  EXPECT_THROW(MarginalizeSchur(H, b, 3, {kept}), core::Error);
}

// Marginalizing the first pose of a chain at the full problem's optimum and re-solving the rest
// with the prior gives back the same optimum (the prior carries the marginalized information).
TEST(Marginalize, ReducedProblemKeepsTheFullOptimum) {
  std::mt19937 rng(67);
  std::vector<core::SE3> truth = {test::RandomPose(rng)};
  for (int k = 1; k < 4; ++k) truth.push_back(Perturbed(truth.back(), rng, 1.0, 0.3));
  std::vector<core::SE3> measured;  // noisy relative poses
  for (int k = 1; k < 4; ++k) {
    measured.push_back(Perturbed(truth[k - 1].Inverse() * truth[k], rng, 0.05, 0.02));
  }
  core::Matrix6d S = core::Matrix6d::Identity();
  S.diagonal() << 10, 10, 10, 30, 30, 30;
  std::vector<std::unique_ptr<ceres::CostFunction>> owned;
  auto prior0 = [&] { return PosePriorFactor::Create(truth[0], S); };
  auto relative = [&](int k) { return RelativePoseFactor::Create(measured[k - 1], S); };
  // A loop closure 0 -> 3 makes the marginalized information matter for pose 3 too.
  const core::SE3 loop = Perturbed(truth[0].Inverse() * truth[3], rng, 0.05, 0.02);

  std::vector<std::array<double, 7>> x(4);
  for (int k = 0; k < 4; ++k) PackPose(Perturbed(truth[k], rng, 0.2, 0.05), x[k].data());
  ceres::Solver::Options options;
  options.function_tolerance = 1e-15;
  options.gradient_tolerance = 1e-15;
  options.parameter_tolerance = 1e-15;
  ceres::Solver::Summary summary;
  {
    ceres::Problem full;
    for (auto& p : x) full.AddParameterBlock(p.data(), 7, new PoseManifold);
    full.AddResidualBlock(prior0(), nullptr, x[0].data());
    for (int k = 1; k < 4; ++k) {
      full.AddResidualBlock(relative(k), nullptr, x[k - 1].data(), x[k].data());
    }
    full.AddResidualBlock(RelativePoseFactor::Create(loop, S), new ceres::HuberLoss(100.0),
                          x[0].data(), x[3].data());
    ceres::Solve(options, &full, &summary);
  }
  const std::vector<std::array<double, 7>> optimum = x;

  // Marginalize pose 0: its prior, the edge 0-1 and the loop 0-3.
  std::unique_ptr<ceres::CostFunction> c_prior(prior0()), c_01(relative(1)),
      c_loop(RelativePoseFactor::Create(loop, S));
  const ceres::HuberLoss huber(100.0);
  const std::vector<ResidualTerm> terms = {{c_prior.get(), nullptr, {x[0].data()}},
                                           {c_01.get(), nullptr, {x[0].data(), x[1].data()}},
                                           {c_loop.get(), &huber, {x[0].data(), x[3].data()}}};
  const LinearizedPrior lin =
      Marginalize(terms, {{x[0].data(), 7, BlockType::kPose}},
                  {{x[1].data(), 7, BlockType::kPose}, {x[3].data(), 7, BlockType::kPose}});
  EXPECT_EQ(lin.J.rows(), 12);
  EXPECT_EQ(lin.num_dropped, 0);

  // Re-solve poses 1..3 from a perturbed start with the prior in place of pose 0's factors.
  for (int k = 1; k < 4; ++k) {
    PackPose(Perturbed(UnpackPose(optimum[k].data()), rng, 0.1, 0.03), x[k].data());
  }
  ceres::Problem reduced;
  for (int k = 1; k < 4; ++k) reduced.AddParameterBlock(x[k].data(), 7, new PoseManifold);
  reduced.AddResidualBlock(MarginalizationPrior::Create(lin), nullptr, x[1].data(), x[3].data());
  for (int k = 2; k < 4; ++k) {
    reduced.AddResidualBlock(relative(k), nullptr, x[k - 1].data(), x[k].data());
  }
  ceres::Solve(options, &reduced, &summary);
  for (int k = 1; k < 4; ++k) {
    const core::SE3 a = UnpackPose(x[k].data()), b = UnpackPose(optimum[k].data());
    EXPECT_LT((a.translation - b.translation).norm(), 1e-6) << k;
    EXPECT_LT(core::AngleOf(a.rotation.conjugate() * b.rotation), 1e-6) << k;
  }
}

// A held (constant) block: the prior conditional on it equals the prior that keeps it with its
// columns dropped (the kept blocks' part of the marginal information and gradient).
TEST(Marginalize, AHeldBlockGivesThePriorConditionalOnIt) {
  std::mt19937 rng(61);
  std::vector<std::array<double, 7>> x(3);
  for (auto& p : x) PackPose(test::RandomPose(rng, 2.0), p.data());
  core::Matrix6d S = core::Matrix6d::Identity();
  S.diagonal() << 10, 10, 10, 30, 30, 30;
  std::unique_ptr<ceres::CostFunction> c_prior(
      PosePriorFactor::Create(Perturbed(UnpackPose(x[0].data()), rng, 0.1, 0.02), S));
  std::unique_ptr<ceres::CostFunction> c_01(RelativePoseFactor::Create(
      Perturbed(UnpackPose(x[0].data()).Inverse() * UnpackPose(x[1].data()), rng, 0.1, 0.02), S));
  std::unique_ptr<ceres::CostFunction> c_02(RelativePoseFactor::Create(
      Perturbed(UnpackPose(x[0].data()).Inverse() * UnpackPose(x[2].data()), rng, 0.1, 0.02), S));
  const std::vector<ResidualTerm> terms = {{c_prior.get(), nullptr, {x[0].data()}},
                                           {c_01.get(), nullptr, {x[0].data(), x[1].data()}},
                                           {c_02.get(), nullptr, {x[0].data(), x[2].data()}}};
  const BlockRef b0{x[0].data(), 7, BlockType::kPose}, b1{x[1].data(), 7, BlockType::kPose},
      b2{x[2].data(), 7, BlockType::kPose};
  const LinearizedPrior both = Marginalize(terms, {b0}, {b1, b2});
  const LinearizedPrior held = Marginalize(terms, {b0}, {b1}, 1e-8, {x[2].data()});
  ASSERT_EQ(held.blocks.size(), 1u);
  ASSERT_EQ(held.J.cols(), 6);
  const Eigen::MatrixXd J1 = both.J.leftCols(6);
  const Eigen::MatrixXd H_both = J1.transpose() * J1, H_held = held.J.transpose() * held.J;
  const Eigen::VectorXd g_both = J1.transpose() * both.r0, g_held = held.J.transpose() * held.r0;
  EXPECT_LT((H_both - H_held).cwiseAbs().maxCoeff(), 1e-9 * H_both.cwiseAbs().maxCoeff());
  EXPECT_LT((g_both - g_held).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, g_both.norm()));
}

TEST(Marginalize, RejectsABlockThatIsNeitherKeptNorMarginalized) {
  std::unique_ptr<ceres::CostFunction> c(
      RelativePoseFactor::Create(core::SE3(), core::Matrix6d::Identity()));
  std::array<double, 7> a{0, 0, 0, 0, 0, 0, 1}, b{1, 0, 0, 0, 0, 0, 1};
  EXPECT_THROW(Marginalize({{c.get(), nullptr, {a.data(), b.data()}}},
                           {{a.data(), 7, BlockType::kPose}}, {}),
               core::Error);
}

}  // namespace
}  // namespace fieldslam::factors
