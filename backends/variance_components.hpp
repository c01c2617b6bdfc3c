#pragma once
/// Variance component estimation (VCE) of the final batch: how much the configured noise of each
/// group of factors (a frontend's relative poses, its loop closures, the GNSS fixes, the IMU
/// intervals, the reprojections, ...) has to be scaled for the solved residuals to agree with
/// it, so the weights between sensors come from the data rather than from the config.
///
/// Method (Koch, "Parameter Estimation and Hypothesis Testing in Linear Models", 2nd ed.,
/// Springer 1999, sec. 3.6; Förstner 1979, AVN 86: 446-453): at the solution, with whitened
/// residuals r_i and whitened Jacobian J (tangent space, held blocks excluded), N = J^T J and
/// R = I - J N^-1 J^T, group g has Omega_g = sum_{i in g} |r_i|^2 and redundancy
/// r_g = tr(R_gg) (sum_g r_g = n - u). Helmert's equations E[Omega_g] = sum_h tr(R_gh R_hg)
/// sigma_h^2 (the priors a known term at sigma 1) give every group's variance factor s_g^2 at
/// once; where their solution is not positive, Förstner's simplified s_g^2 = Omega_g / r_g is
/// taken. Each group's sqrt-information is multiplied by 1/s_g and the batch solved again,
/// until every factor of an iteration is within the tolerance of 1. Near convergence the two
/// agree; from far off (sigmas 3x wrong, test/backends/variance_components_test.cpp) Helmert's
/// needs 1-9 re-solves where the simplified one had not converged after 10.
///
/// The traces are Monte Carlo estimates (Koch & Kusche 2002, J. Geodesy 76: 259-268): for
/// whitened noise e_h ~ N(0, I) in the rows of group h alone, the least-squares fit's residual
/// v = R e_h has E|v_g|^2 = tr(R_gh R_hg). One sparse LDLT of N, a few dozen solves per group;
/// a fixed seed keeps runs repeatable. The simple share n_g (1 - u/n) is not used: it is wrong
/// by a large factor when one group fixes most of the parameters (an odometry chain against a
/// few GNSS fixes).
///
/// Robust losses: each residual block enters with its IRLS weight w_i = rho'(|r_i|^2) (1 without
/// a loss) in Omega_g and in J, the weights the robust solution is the weighted least-squares
/// solution of; an outlier a loss holds thus does not inflate its group's variance.
///
/// Priors ("prior", "marginalization") hold the gauge and the initial values: they are not a
/// group and keep their weight.

#include <map>
#include <string>
#include <vector>

#include "backends/graph_state.hpp"
#include "backends/sliding_window_types.hpp"

namespace fieldslam::backends {

/// The group of a factor for VCE: its source ("odometry", "gnss", "imu", "lidar", ...), its
/// loop closures apart ("lidar loop"); empty for priors, which are not estimated.
std::string VarianceGroupOf(const WindowFactor& factor);

/// One group's figures at a solution, in its current whitening.
struct VarianceGroupEstimate {
  std::string group;        ///< VarianceGroupOf.
  int factors = 0;          ///< Residual blocks.
  int residuals = 0;        ///< Residual rows n_g.
  double omega = 0.0;       ///< Weighted sum of squared whitened residuals Omega_g.
  double redundancy = 0.0;  ///< r_g (Monte Carlo estimate of the trace).
  bool held = false;        ///< Named in `held`: not estimated.
  /// s_g^2 (Helmert, or Omega_g / r_g); 1 when held or the redundancy is too small
  /// (kMinRedundancy).
  double variance_factor = 1.0;
};

/// Estimates every group's variance factor of `factors` at the block values of `state` (the
/// blocks the factors name; held blocks are not parameters). `samples` Monte Carlo draws of
/// the traces per group. `held` groups keep their weight (factor 1; a known term of Helmert's
/// equations). Groups sorted by name. Throws kNumerical when the normal matrix cannot be
/// factored.
std::vector<VarianceGroupEstimate> EstimateVarianceGroups(GraphState& state,
                                                          const std::vector<WindowFactor>& factors,
                                                          const std::vector<std::string>& held = {},
                                                          int samples = 64);

/// A group with less redundancy than this keeps its factor (its estimate is too noisy).
constexpr double kMinRedundancy = 5.0;

/// The largest |s_g^2 - 1| of the estimates (0 without groups).
double LargestVarianceChange(const std::vector<VarianceGroupEstimate>& estimates);

/// The accumulated variance factors of the groups over the VCE iterations.
class VarianceComponents {
 public:
  /// Scales every grouped factor's residual by 1 / sqrt(its group's accumulated factor)
  /// (the cost is wrapped; the loss stays, so its scale stays in sigmas).
  void Apply(std::vector<WindowFactor>& factors) const;
  /// Multiplies the groups' accumulated factors by this iteration's estimates (each clamped to
  /// [1e-4, 1e4]). A group whose estimate swings back across 1 (the robust losses make the fit
  /// depend on the weights, and the iteration can cycle) takes half the step (in log) from then
  /// on, halved again at each further swing.
  void Update(const std::vector<VarianceGroupEstimate>& estimates);
  /// Accumulated variance factor by group (configured variance times this is the estimate).
  const std::map<std::string, double>& factors() const { return variance_; }

 private:
  struct Group {
    double last_step = 0.0;  // log of the last estimate
    double fraction = 1.0;   // of the log step taken
  };
  std::map<std::string, double> variance_;
  std::map<std::string, Group> groups_;
};

}  // namespace fieldslam::backends
