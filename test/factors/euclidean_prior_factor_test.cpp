// EuclideanPriorFactor (factors/euclidean_prior_factor.hpp), as the estimator uses it: the
// initial speed and biases (9) and the GNSS clock offset (1); the residual S (x - prior) and its
// analytic Jacobian S through test/support's checker.
#include "factors/euclidean_prior_factor.hpp"

#include <gtest/gtest.h>

#include <random>

#include "test/support/jacobian_check.hpp"

namespace fieldslam::factors {
namespace {

template <int N>
typename EuclideanPriorFactor<N>::Matrix RandomSqrtInformation(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.5, 0.5), d(1.0, 10.0);
  typename EuclideanPriorFactor<N>::Matrix S = EuclideanPriorFactor<N>::Matrix::Zero();
  for (int r = 0; r < N; ++r)
    for (int c = r; c < N; ++c) S(r, c) = r == c ? d(rng) : u(rng);
  return S;
}

template <int N>
Eigen::Matrix<double, N, 1> RandomVector(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = u(rng);
  return v;
}

template <int N>
void CheckPrior(std::mt19937& rng) {
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix<double, N, 1> prior = RandomVector<N>(rng);
    const typename EuclideanPriorFactor<N>::Matrix S = RandomSqrtInformation<N>(rng);
    const EuclideanPriorFactor<N> cost(prior, S);
    Eigen::Matrix<double, N, 1> x = prior;
    Eigen::Matrix<double, N, 1> r;
    const double* params[] = {x.data()};
    ASSERT_TRUE(cost.Evaluate(params, r.data(), nullptr));
    EXPECT_LT(r.norm(), 1e-15) << "N = " << N << ": not zero at the prior";
    x = RandomVector<N>(rng);
    Eigen::Matrix<double, N, N, Eigen::RowMajor> J;
    double* jacobians[] = {J.data()};
    ASSERT_TRUE(cost.Evaluate(params, r.data(), jacobians));
    EXPECT_LT((r - S * (x - prior)).norm(), 1e-12) << "N = " << N << ", trial " << trial;
    EXPECT_TRUE(J.isApprox(S)) << "N = " << N << ", trial " << trial;
    EXPECT_TRUE(test::CheckJacobians(cost, {x.data()}, {})) << "N = " << N << ", trial " << trial;
  }
}

TEST(EuclideanPriorFactor, SpeedAndBiasesResidualAndJacobian) {
  std::mt19937 rng(51);
  CheckPrior<9>(rng);
}

TEST(EuclideanPriorFactor, ClockOffsetResidualAndJacobian) {
  std::mt19937 rng(53);
  CheckPrior<1>(rng);
}

TEST(EuclideanPriorFactor, JacobiansAreOptionalPerBlock) {
  const EuclideanPriorFactor<1> cost(Eigen::Matrix<double, 1, 1>(0.5),
                                     EuclideanPriorFactor<1>::Matrix(4.0));
  double x = 1.0, r = 0.0;
  const double* params[] = {&x};
  double* jacobians[] = {nullptr};
  ASSERT_TRUE(cost.Evaluate(params, &r, jacobians));
  EXPECT_DOUBLE_EQ(r, 2.0);  // 4 * (1.0 - 0.5)
}

}  // namespace
}  // namespace fieldslam::factors
