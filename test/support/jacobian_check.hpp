#pragma once
/// A Jacobian test every factor gets for free (in the spirit of gtsam's factorTesting.h and
/// ceres' GradientChecker): the Jacobians a cost function reports (analytic or autodiff, ambient)
/// times each block's PlusJacobian are compared with central differences taken through the
/// manifold, (r(x [+] h e_k) - r(x [+] -h e_k)) / 2h, for every tangent direction of every block.

#include <ceres/cost_function.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <vector>

namespace fieldslam::test {

/// Tolerances of CheckJacobians.
struct JacobianCheckOptions {
  double step = 1e-6;       ///< Central-difference step in the tangent.
  double tolerance = 1e-6;  ///< Allowed max |J_analytic - J_numeric| / max(1, max |J|).
};

/// Checks every Jacobian of `cost` at `parameters`; `manifolds[i]` is the manifold of block i or
/// nullptr for a Euclidean block (an empty vector: all Euclidean). The values are not modified.
::testing::AssertionResult CheckJacobians(const ceres::CostFunction& cost,
                                          const std::vector<double*>& parameters,
                                          const std::vector<const ceres::Manifold*>& manifolds,
                                          const JacobianCheckOptions& options = {});

}  // namespace fieldslam::test
