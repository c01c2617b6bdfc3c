#pragma once
/// A prior on a Euclidean block of N values: r = S (x - x_prior), S = sqrt_information (N x N).
/// Used for the initial speed and biases [v, b_g, b_a] (9) and the GNSS clock offset (1).
/// Analytic: the Jacobian is S.

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

namespace fieldslam::factors {

/// Residual of an N-vector against its prior.
template <int N>
class EuclideanPriorFactor final : public ceres::SizedCostFunction<N, N> {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N, Eigen::RowMajor>;

  EuclideanPriorFactor(const Vector& x_prior, const Matrix& sqrt_information)
      : x_prior_(x_prior), sqrt_information_(sqrt_information) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Vector> x(parameters[0]);
    Eigen::Map<Vector> r(residuals);
    r = sqrt_information_ * (x - x_prior_);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Matrix> J(jacobians[0]);
      J = sqrt_information_;
    }
    return true;
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const Vector x_prior_;
  const Matrix sqrt_information_;
};

}  // namespace fieldslam::factors
