#include "test/support/manifold_check.hpp"

#include <Eigen/Core>
#include <sstream>
#include <vector>

namespace fieldslam::test {

namespace {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// |Minus(a, b)|, the manifold distance of two points.
double Distance(const ceres::Manifold& manifold, const double* a, const double* b) {
  Eigen::VectorXd d(manifold.TangentSize());
  manifold.Minus(a, b, d.data());
  return d.norm();
}

}  // namespace

::testing::AssertionResult CheckManifoldAxioms(const ceres::Manifold& manifold, const double* x,
                                               const double* delta, const double* y,
                                               double tolerance) {
  const int n = manifold.AmbientSize();
  const int t = manifold.TangentSize();
  std::ostringstream failures;
  auto fail = [&failures](const std::string& what, double value) {
    failures << what << ": " << value << "\n";
  };

  Eigen::VectorXd zero = Eigen::VectorXd::Zero(t);
  std::vector<double> buffer(n);
  Eigen::VectorXd tangent(t);

  manifold.Plus(x, zero.data(), buffer.data());
  if (Distance(manifold, buffer.data(), x) > tolerance) {
    fail("Plus(x, 0) != x", Distance(manifold, buffer.data(), x));
  }
  for (int i = 0; i < n; ++i) {
    if (std::abs(buffer[i] - x[i]) > tolerance) fail("Plus(x, 0) changes coordinate", i);
  }
  manifold.Minus(x, x, tangent.data());
  if (tangent.norm() > tolerance) fail("Minus(x, x) != 0", tangent.norm());

  manifold.Plus(x, delta, buffer.data());
  manifold.Minus(buffer.data(), x, tangent.data());
  const double e3 = (tangent - Eigen::Map<const Eigen::VectorXd>(delta, t)).norm();
  if (e3 > tolerance) fail("Minus(Plus(x, d), x) != d", e3);

  manifold.Minus(y, x, tangent.data());
  manifold.Plus(x, tangent.data(), buffer.data());
  if (Distance(manifold, buffer.data(), y) > tolerance) {
    fail("Plus(x, Minus(y, x)) != y", Distance(manifold, buffer.data(), y));
  }

  // Jacobians against central differences.
  const double h = 1e-6;
  RowMatrixXd plus_jacobian(n, t), minus_jacobian(t, n);
  manifold.PlusJacobian(x, plus_jacobian.data());
  manifold.MinusJacobian(x, minus_jacobian.data());
  Eigen::MatrixXd plus_numeric(n, t);
  std::vector<double> a(n), b(n);
  for (int k = 0; k < t; ++k) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(t);
    d(k) = h;
    manifold.Plus(x, d.data(), a.data());
    d(k) = -h;
    manifold.Plus(x, d.data(), b.data());
    for (int i = 0; i < n; ++i) plus_numeric(i, k) = (a[i] - b[i]) / (2.0 * h);
  }
  const double e5 = (plus_numeric - plus_jacobian).cwiseAbs().maxCoeff();
  if (e5 > 1e-6) fail("PlusJacobian differs from numeric", e5);

  Eigen::MatrixXd minus_numeric(t, n);
  Eigen::VectorXd ta(t), tb(t);
  for (int i = 0; i < n; ++i) {
    std::vector<double> yp(x, x + n), ym(x, x + n);
    yp[i] += h;
    ym[i] -= h;
    manifold.Minus(yp.data(), x, ta.data());
    manifold.Minus(ym.data(), x, tb.data());
    minus_numeric.col(i) = (ta - tb) / (2.0 * h);
  }
  // Off the manifold (e.g. a quaternion's norm) Minus may be flat or not; compare only along the
  // manifold's tangent, i.e. MinusJacobian * PlusJacobian against the numeric one times it.
  const double e6 =
      (minus_numeric * plus_jacobian - minus_jacobian * plus_jacobian).cwiseAbs().maxCoeff();
  if (e6 > 1e-6) fail("MinusJacobian differs from numeric along the tangent", e6);

  const double e7 =
      (minus_jacobian * plus_jacobian - Eigen::MatrixXd::Identity(t, t)).cwiseAbs().maxCoeff();
  if (e7 > tolerance) fail("MinusJacobian * PlusJacobian != I", e7);

  RowMatrixXd ambient_matrix = RowMatrixXd::Random(3, n);
  RowMatrixXd tangent_matrix(3, t);
  manifold.RightMultiplyByPlusJacobian(x, 3, ambient_matrix.data(), tangent_matrix.data());
  const double e8 = (tangent_matrix - ambient_matrix * plus_jacobian).cwiseAbs().maxCoeff();
  if (e8 > tolerance) fail("RightMultiplyByPlusJacobian != J * PlusJacobian", e8);

  if (!failures.str().empty()) return ::testing::AssertionFailure() << failures.str();
  return ::testing::AssertionSuccess();
}

}  // namespace fieldslam::test
