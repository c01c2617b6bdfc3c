#include "test/support/jacobian_check.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <sstream>

namespace fieldslam::test {

namespace {
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
}  // namespace

::testing::AssertionResult CheckJacobians(const ceres::CostFunction& cost,
                                          const std::vector<double*>& parameters,
                                          const std::vector<const ceres::Manifold*>& manifolds,
                                          const JacobianCheckOptions& options) {
  const auto& sizes = cost.parameter_block_sizes();
  const int num_blocks = static_cast<int>(sizes.size());
  if (static_cast<int>(parameters.size()) != num_blocks ||
      (!manifolds.empty() && static_cast<int>(manifolds.size()) != num_blocks)) {
    return ::testing::AssertionFailure()
           << "block counts differ: cost " << num_blocks << ", parameters " << parameters.size()
           << ", manifolds " << manifolds.size();
  }
  const int m = cost.num_residuals();
  std::vector<RowMatrixXd> J_ambient(num_blocks);
  std::vector<double*> J_ptrs(num_blocks);
  for (int i = 0; i < num_blocks; ++i) {
    J_ambient[i].resize(m, sizes[i]);
    J_ptrs[i] = J_ambient[i].data();
  }
  Eigen::VectorXd r0(m);
  if (!cost.Evaluate(parameters.data(), r0.data(), J_ptrs.data())) {
    return ::testing::AssertionFailure() << "Evaluate failed at the linearization point";
  }
  if (!r0.allFinite()) return ::testing::AssertionFailure() << "residual not finite";

  std::ostringstream failures;
  bool ok = true;
  for (int i = 0; i < num_blocks; ++i) {
    const ceres::Manifold* manifold = manifolds.empty() ? nullptr : manifolds[i];
    const int ambient = sizes[i];
    const int tangent = manifold ? manifold->TangentSize() : ambient;
    RowMatrixXd plus_jacobian = RowMatrixXd::Identity(ambient, tangent);
    if (manifold) manifold->PlusJacobian(parameters[i], plus_jacobian.data());
    const Eigen::MatrixXd J_analytic = J_ambient[i] * plus_jacobian;

    Eigen::MatrixXd J_numeric(m, tangent);
    std::vector<double> x0(parameters[i], parameters[i] + ambient);
    std::vector<double*> perturbed = parameters;
    std::vector<double> x_plus(ambient), x_minus(ambient);
    Eigen::VectorXd r_plus(m), r_minus(m);
    for (int k = 0; k < tangent; ++k) {
      Eigen::VectorXd delta = Eigen::VectorXd::Zero(tangent);
      delta(k) = options.step;
      if (manifold) {
        manifold->Plus(x0.data(), delta.data(), x_plus.data());
        delta(k) = -options.step;
        manifold->Plus(x0.data(), delta.data(), x_minus.data());
      } else {
        x_plus = x0;
        x_minus = x0;
        x_plus[k] += options.step;
        x_minus[k] -= options.step;
      }
      perturbed[i] = x_plus.data();
      const bool ok_plus = cost.Evaluate(perturbed.data(), r_plus.data(), nullptr);
      perturbed[i] = x_minus.data();
      const bool ok_minus = cost.Evaluate(perturbed.data(), r_minus.data(), nullptr);
      perturbed[i] = parameters[i];
      if (!ok_plus || !ok_minus) {
        return ::testing::AssertionFailure()
               << "Evaluate failed at a perturbation of block " << i << " direction " << k;
      }
      J_numeric.col(k) = (r_plus - r_minus) / (2.0 * options.step);
    }
    const double scale = std::max(1.0, J_numeric.cwiseAbs().maxCoeff());
    const double error = (J_analytic - J_numeric).cwiseAbs().maxCoeff();
    if (!(error <= options.tolerance * scale)) {
      ok = false;
      failures << "block " << i << ": max |J - J_numeric| = " << error << " (scale " << scale
               << ", tolerance " << options.tolerance << ")\nanalytic (tangent):\n"
               << J_analytic << "\nnumeric:\n"
               << J_numeric << "\n";
    }
  }
  if (!ok) return ::testing::AssertionFailure() << failures.str();
  return ::testing::AssertionSuccess();
}

}  // namespace fieldslam::test
