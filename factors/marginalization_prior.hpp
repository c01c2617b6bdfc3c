#pragma once
/// The marginalization prior: what the factors of marginalized states leave on the states that
/// remain, as a linearized residual (Sibley et al. 2010; Leutenegger et al., OKVIS, IJRR 2015,
/// sec. IV-E; Qin et al., VINS-Mono, 2018).
///
/// Linearizing the residual blocks that touch the marginalized states m around the current
/// values gives, in the tangent dx = [dx_m; dx_k], the Gauss-Newton quadratic
/// 1/2 dx^T H dx + b^T dx (H = sum J^T J, b = sum J^T r, the gradient). Minimizing over dx_m
/// leaves the Schur complement
///   H* = H_kk - H_km H_mm^+ H_mk,   b* = b_k - H_km H_mm^+ b_m,
/// and with H* = V diag(lambda) V^T (eigenvalues below a threshold dropped) the same quadratic is
/// 1/2 |r0 + J dx_k|^2 + const with J = diag(sqrt(lambda)) V^T, r0 = diag(1/sqrt(lambda)) V^T b*.
/// MarginalizationPrior evaluates
///   r(x) = r0 + J (x [-] x0),
/// block by block: Euclidean blocks x - x0; pose blocks (factors/parameter_layout.hpp) the pose
/// manifold's (t - t0, Log(q0^-1 q)), whose Jacobian in the tangent of q is J_r^-1(Log(q0^-1 q)).
/// The Jacobians handed to Ceres are ambient (row-major), lifted as in parameter_layout.hpp.

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <vector>

namespace fieldslam::factors {

/// How a parameter block of the prior is perturbed.
enum class BlockType {
  kEuclidean,  ///< x + dx, tangent size = ambient size.
  kPose,       ///< PoseManifold, 7 ambient, 6 tangent.
};

/// One parameter block the prior constrains, with its linearization point x0.
struct PriorBlock {
  BlockType type = BlockType::kEuclidean;  ///< Perturbation of the block.
  std::vector<double> x0;                  ///< Linearization point (ambient values).

  /// Ambient size (doubles).
  int AmbientSize() const { return static_cast<int>(x0.size()); }
  /// Tangent size.
  int TangentSize() const { return type == BlockType::kPose ? 6 : AmbientSize(); }
};

/// The linearized prior 1/2 |r0 + J dx|^2 over the stacked tangents of `blocks`.
struct LinearizedPrior {
  std::vector<PriorBlock> blocks;  ///< Kept blocks in the column order of J.
  Eigen::MatrixXd J;               ///< rank x sum of tangent sizes.
  Eigen::VectorXd r0;              ///< rank residual at x0.
  int num_dropped = 0;             ///< Eigen-directions of H* dropped as unobservable.
};

/// Schur-complements the first `marginalized_size` tangent coordinates out of (H, b) and factors
/// the rest into (J, r0). `kept_blocks` describe the remaining coordinates in order (their tangent
/// sizes must sum to H.rows() - marginalized_size). Eigenvalues of H* at or below
/// `eigenvalue_threshold` (and of H_mm, for its pseudo-inverse) are dropped. Throws
/// kInvalidArgument on inconsistent sizes.
LinearizedPrior MarginalizeSchur(const Eigen::MatrixXd& H, const Eigen::VectorXd& b,
                                 int marginalized_size, std::vector<PriorBlock> kept_blocks,
                                 double eigenvalue_threshold = 1e-8);

/// A parameter block referred to while linearizing: its values (not owned) and its type.
struct BlockRef {
  double* values = nullptr;                ///< The block's current values (owned by the caller).
  int ambient_size = 0;                    ///< Doubles in the block.
  BlockType type = BlockType::kEuclidean;  ///< Perturbation of the block.
};

/// One residual block to linearize; the cost and loss functions are borrowed, not owned.
struct ResidualTerm {
  const ceres::CostFunction* cost = nullptr;  ///< Borrowed.
  const ceres::LossFunction* loss = nullptr;  ///< Borrowed; nullptr for plain least squares.
  std::vector<double*> blocks;                ///< Parameter blocks, in the cost's order.
};

/// Linearizes `terms` at the current values of their blocks (robust losses by the square root of
/// rho', as an iteratively reweighted step) and marginalizes `marginalized` out. Every block of
/// every term must be in `marginalized`, `kept` or `held`: held blocks are known (calibrated
/// extrinsics held constant): the prior is conditional on their values, and their Jacobians are
/// never asked for. Throws kInvalidArgument otherwise, kNumerical when a cost function fails to
/// evaluate.
LinearizedPrior Marginalize(const std::vector<ResidualTerm>& terms,
                            const std::vector<BlockRef>& marginalized,
                            const std::vector<BlockRef>& kept, double eigenvalue_threshold = 1e-8,
                            const std::vector<const double*>& held = {});

/// r(x) = r0 + J (x [-] x0) over the kept blocks of a LinearizedPrior.
class MarginalizationPrior final : public ceres::CostFunction {
 public:
  explicit MarginalizationPrior(LinearizedPrior prior);

  /// A new prior, owned by the caller (the sliding window keeps it in a shared_ptr and builds its
  /// problems with DO_NOT_TAKE_OWNERSHIP; a default ceres::Problem would take ownership), added
  /// with the kept blocks in the order of prior.blocks.
  static ceres::CostFunction* Create(LinearizedPrior prior) {
    return new MarginalizationPrior(std::move(prior));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  /// The linearization this prior was built from.
  const LinearizedPrior& prior() const { return prior_; }

 private:
  const LinearizedPrior prior_;
  std::vector<int> tangent_offsets_;
};

}  // namespace fieldslam::factors
