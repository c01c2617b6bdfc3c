#include "backends/variance_components.hpp"

#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

#include <Eigen/QR>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "core/error.hpp"
#include "factors/pose_manifold.hpp"

namespace fieldslam::backends {

namespace {

// A cost whose residuals and Jacobians are the wrapped cost's times `scale`: its
// sqrt-information times scale (the variance divided by scale^2).
class ScaledCost final : public ceres::CostFunction {
 public:
  ScaledCost(std::shared_ptr<ceres::CostFunction> inner, double scale)
      : inner_(std::move(inner)), scale_(scale) {
    set_num_residuals(inner_->num_residuals());
    *mutable_parameter_block_sizes() = inner_->parameter_block_sizes();
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (!inner_->Evaluate(parameters, residuals, jacobians)) return false;
    const int n = num_residuals();
    for (int i = 0; i < n; ++i) residuals[i] *= scale_;
    if (jacobians == nullptr) return true;
    const auto& sizes = parameter_block_sizes();
    for (std::size_t b = 0; b < sizes.size(); ++b) {
      if (jacobians[b] == nullptr) continue;
      for (int k = 0; k < n * sizes[b]; ++k) jacobians[b][k] *= scale_;
    }
    return true;
  }

 private:
  std::shared_ptr<ceres::CostFunction> inner_;
  double scale_;
};

// The whitened system at the solution: J (rows weighted by sqrt(w_i)), the weighted squared
// norm of each factor's residual, and each factor's first row.
// Rows without information (a zero row of a sqrt-information: no residual, no Jacobian; e.g.
// the right-image row of a reprojection without a right match) are not observations: their
// mask is 0.
struct Linearization {
  Eigen::SparseMatrix<double, Eigen::RowMajor> J;
  Eigen::VectorXd mask;                 // 1 for a row that is an observation, else 0
  std::vector<double> weighted_square;  // w_i |r_i|^2, by factor
  std::vector<int> first_row;           // by factor, plus the total at the end
};

Linearization Linearize(GraphState& state, const std::vector<WindowFactor>& factors) {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  factors::PoseManifold manifold;
  std::set<BlockKey> used;
  ceres::Problem::EvaluateOptions eo;
  for (const WindowFactor& f : factors) {
    std::vector<double*> blocks;
    for (const BlockKey& key : f.blocks) {
      double* values = state.Values(key);
      if (values == nullptr)
        core::ThrowInvalidArgument("variance components: a factor from " + f.source +
                                   " names a block the graph does not hold");
      if (used.insert(key).second) {
        problem.AddParameterBlock(values, state.SizeOf(key),
                                  state.IsPose(key) ? &manifold : nullptr);
        if (!state.IsConstant(key)) eo.parameter_blocks.push_back(values);
      }
      blocks.push_back(values);
    }
    eo.residual_blocks.push_back(problem.AddResidualBlock(f.cost.get(), nullptr, blocks));
  }
  eo.apply_loss_function = false;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(eo, nullptr, &residuals, nullptr, &crs))
    core::ThrowNumerical("variance components: the factors cannot be evaluated at the solution");
  Linearization out;
  out.J = Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor>>(
      crs.num_rows, crs.num_cols, static_cast<Eigen::Index>(crs.values.size()), crs.rows.data(),
      crs.cols.data(), crs.values.data());
  Eigen::VectorXd row_weight = Eigen::VectorXd::Ones(crs.num_rows);
  int row = 0;
  for (const WindowFactor& f : factors) {
    const int n = f.cost->num_residuals();
    double square = 0.0;
    for (int k = 0; k < n; ++k) square += residuals[row + k] * residuals[row + k];
    double weight = 1.0;
    if (f.loss) {
      double rho[3];
      f.loss->Evaluate(square, rho);
      weight = std::max(rho[1], 0.0);
    }
    if (!std::isfinite(square)) weight = 0.0, square = 0.0;
    out.first_row.push_back(row);
    out.weighted_square.push_back(weight * square);
    row_weight.segment(row, n).setConstant(std::sqrt(weight));
    row += n;
  }
  out.first_row.push_back(row);
  out.mask = Eigen::VectorXd::Ones(crs.num_rows);
  for (int i = 0; i < crs.num_rows; ++i) {
    if (row_weight(i) == 0.0 || (residuals[i] == 0.0 && out.J.row(i).norm() == 0.0))
      out.mask(i) = 0.0;
  }
  out.J = row_weight.asDiagonal() * out.J;
  return out;
}

// Helmert's coefficients by Monte Carlo: T(g, h) = E|v_g|^2 for unit whitened noise in the rows
// of group h alone (row_group: a row's group, -1 for a row that is no observation), v the
// least-squares fit's residual. T(g, h) = tr(R_gh R_hg) with R = I - J N^-1 J^T; the row sums
// are the redundancies r_g.
Eigen::MatrixXd HelmertCoefficients(const Eigen::SparseMatrix<double, Eigen::RowMajor>& J,
                                    const std::vector<int>& row_group, int num_groups,
                                    int samples) {
  Eigen::SparseMatrix<double> N = (J.transpose() * J).pruned();
  // Held directions (a zero column) and round-off: a tiny ridge keeps N factorable without
  // moving the traces.
  double max_diagonal = 0.0;
  for (Eigen::Index i = 0; i < N.cols(); ++i) max_diagonal = std::max(max_diagonal, N.coeff(i, i));
  Eigen::SparseMatrix<double> ridge(N.rows(), N.cols());
  ridge.setIdentity();
  N += ridge * (1e-12 * std::max(max_diagonal, 1.0));
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(N);
  if (ldlt.info() != Eigen::Success)
    core::ThrowNumerical("variance components: the normal matrix cannot be factored");
  std::mt19937 rng(20261224u);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd E(J.rows(), samples);
  for (Eigen::Index j = 0; j < E.cols(); ++j)
    for (Eigen::Index i = 0; i < E.rows(); ++i) E(i, j) = normal(rng);
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(num_groups, num_groups);
  for (int h = 0; h < num_groups; ++h) {
    Eigen::MatrixXd E_h = E;
    for (Eigen::Index i = 0; i < E.rows(); ++i)
      if (row_group[i] != h) E_h.row(i).setZero();
    const Eigen::MatrixXd X = ldlt.solve(J.transpose() * E_h);
    E_h -= J * X;  // the fit's residuals
    for (Eigen::Index i = 0; i < E_h.rows(); ++i)
      if (row_group[i] >= 0) T(row_group[i], h) += E_h.row(i).squaredNorm();
  }
  return T / static_cast<double>(std::max(samples, 1));
}

// Helmert's equations E[Omega_g] = sum_h T(g, h) sigma_h^2 for the estimated groups (the others,
// and the priors in the last row and column, at 1). Förstner's Omega_g / r_g for every group
// when their solution is not positive.
Eigen::VectorXd SolveHelmert(const Eigen::MatrixXd& T, const Eigen::VectorXd& omega,
                             const std::vector<bool>& estimated) {
  const int n = static_cast<int>(T.rows());
  std::vector<int> free;
  for (int g = 0; g + 1 < n; ++g)
    if (estimated[g]) free.push_back(g);
  Eigen::VectorXd out = Eigen::VectorXd::Ones(n - 1);
  if (free.empty()) return out;
  const int m = static_cast<int>(free.size());
  Eigen::MatrixXd A(m, m);
  Eigen::VectorXd b(m);
  for (int i = 0; i < m; ++i) {
    b(i) = omega(free[i]);
    for (int h = 0; h < n; ++h) {
      const bool held = h + 1 == n || !estimated[h];
      if (held) b(i) -= T(free[i], h);
    }
    for (int j = 0; j < m; ++j) A(i, j) = T(free[i], free[j]);
  }
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
  const bool positive = x.allFinite() && (x.array() > 0.0).all();
  for (int i = 0; i < m; ++i)
    out(free[i]) = positive ? x(i) : omega(free[i]) / T.row(free[i]).sum();
  return out;
}

}  // namespace

std::string VarianceGroupOf(const WindowFactor& factor) {
  if (factor.source == "prior" || factor.source == "marginalization" || factor.source.empty())
    return {};
  return factor.loop_closure ? factor.source + " loop" : factor.source;
}

std::vector<VarianceGroupEstimate> EstimateVarianceGroups(GraphState& state,
                                                          const std::vector<WindowFactor>& factors,
                                                          const std::vector<std::string>& held,
                                                          int samples) {
  const Linearization lin = Linearize(state, factors);
  std::map<std::string, VarianceGroupEstimate> groups;
  for (const WindowFactor& f : factors) {
    const std::string name = VarianceGroupOf(f);
    if (!name.empty()) groups[name].group = name;
  }
  std::map<std::string, int> index;  // the groups by name; the priors last
  for (const auto& [name, g] : groups) index.emplace(name, static_cast<int>(index.size()));
  const int priors = static_cast<int>(index.size());
  std::vector<int> row_group(lin.mask.size(), -1);
  Eigen::VectorXd omega = Eigen::VectorXd::Zero(priors + 1);
  for (std::size_t i = 0; i < factors.size(); ++i) {
    const std::string name = VarianceGroupOf(factors[i]);
    const int k = name.empty() ? priors : index.at(name);
    const int first = lin.first_row[i];
    const int n = lin.first_row[i + 1] - first;
    for (int r = first; r < first + n; ++r)
      if (lin.mask(r) > 0.0) row_group[r] = k;
    omega(k) += lin.weighted_square[i];
    if (name.empty()) continue;
    VarianceGroupEstimate& g = groups[name];
    g.factors += 1;
    g.residuals += static_cast<int>(lin.mask.segment(first, n).sum());
    g.omega += lin.weighted_square[i];
  }
  const Eigen::MatrixXd T = HelmertCoefficients(lin.J, row_group, priors + 1, samples);
  std::vector<bool> estimated(priors, false);
  for (auto& [name, g] : groups) {
    g.redundancy = T.row(index.at(name)).sum();
    g.held = std::find(held.begin(), held.end(), name) != held.end();
    estimated[index.at(name)] = !g.held && g.redundancy >= kMinRedundancy;
  }
  const Eigen::VectorXd factor = SolveHelmert(T, omega, estimated);
  std::vector<VarianceGroupEstimate> out;
  for (auto& [name, g] : groups) {
    g.variance_factor = factor(index.at(name));
    out.push_back(g);
  }
  return out;
}

void VarianceComponents::Apply(std::vector<WindowFactor>& factors) const {
  for (WindowFactor& f : factors) {
    const auto it = variance_.find(VarianceGroupOf(f));
    if (it == variance_.end() || it->second == 1.0) continue;
    f.cost = std::make_shared<ScaledCost>(f.cost, 1.0 / std::sqrt(it->second));
  }
}

void VarianceComponents::Update(const std::vector<VarianceGroupEstimate>& estimates) {
  for (const VarianceGroupEstimate& g : estimates) {
    if (!std::isfinite(g.variance_factor)) continue;
    const double step = std::log(std::clamp(g.variance_factor, 1e-4, 1e4));
    Group& group = groups_[g.group];
    if (step * group.last_step < 0.0) group.fraction *= 0.5;  // swung back: damp
    group.last_step = step;
    variance_[g.group] = variance_.count(g.group) ? variance_[g.group] : 1.0;
    variance_[g.group] *= std::exp(group.fraction * step);
  }
}

double LargestVarianceChange(const std::vector<VarianceGroupEstimate>& estimates) {
  double change = 0.0;
  for (const VarianceGroupEstimate& g : estimates) {
    if (std::isfinite(g.variance_factor))
      change = std::max(change, std::abs(g.variance_factor - 1.0));
  }
  return change;
}

}  // namespace fieldslam::backends
