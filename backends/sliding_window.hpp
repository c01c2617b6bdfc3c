#pragma once
/// The sliding window: the active subset of the graph's keyframes (graph_state.hpp) in one
/// Ceres problem, with Schur-complement marginalization of the oldest keyframe into a prior.
///
/// The window holds no state of its own: its blocks are the GraphState's, which Solve writes in
/// place; the window keeps which keyframes and landmarks are active, its factors and its
/// marginalization prior. AddKeyframe activates (the ids increase), MarginalizeOldest
/// deactivates. Constructed without a GraphState it owns one (a window of its own, tests).
/// Parameter blocks (factors/parameter_layout.hpp): per keyframe a
/// pose [t q] (7, PoseManifold) and a speed-bias [v b_g b_a] (9, only when a factor uses it);
/// shared blocks: the world-to-geo alignment (7 full or 4 yaw-only) and the GNSS clock
/// offset (1). Factors name their blocks by BlockKey; the window owns the cost functions
/// (shared) and builds a fresh Ceres problem for each solve (DO_NOT_TAKE_OWNERSHIP), which
/// keeps the solve deterministic and the bookkeeping in one place.
///
/// Marginalization (Sibley et al. 2010; Leutenegger et al., OKVIS, IJRR 2015): the factors
/// touching the oldest keyframe's blocks (including an earlier prior) are linearized at the
/// current values, its blocks are eliminated by the Schur complement
/// (factors/marginalization_prior.hpp), and the result becomes one MarginalizationPrior on the
/// blocks those factors also touched. Nothing is dropped: the information of every removed
/// factor lives on in the prior.

#include <ceres/cost_function.h>
#include <ceres/covariance.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "backends/backend_options.hpp"
#include "backends/graph_state.hpp"
#include "backends/sliding_window_types.hpp"
#include "core/state.hpp"
#include "factors/marginalization_prior.hpp"
#include "factors/pose_manifold.hpp"

namespace fieldslam::backends {

/// Keyframe states + factors + marginalization prior.
class SlidingWindow {
 public:
  /// A window over a GraphState of its own.
  explicit SlidingWindow(const WindowOptions& options);
  /// A window over `graph` (not owned; it must outlive the window).
  SlidingWindow(const WindowOptions& options, GraphState& graph);

  /// Activates a keyframe (ids must increase) at `state`, adding it to the graph when absent.
  void AddKeyframe(std::int64_t id, const core::NavState& state);
  /// Sets a shared block's values (creating it); `constant` blocks are never optimized.
  void SetSharedBlock(BlockKind kind, const std::vector<double>& values, bool constant);
  /// Adds a factor; every block it names must exist. Throws kInvalidArgument otherwise.
  void AddFactor(WindowFactor factor);
  /// Removes the factors with these costs (a withdrawn loop); returns how many.
  std::size_t RemoveFactors(const std::vector<std::shared_ptr<ceres::CostFunction>>& costs);
  /// Activates a landmark block at [anchor bearing x/z, y/z, inverse depth] (ids unique in the
  /// window).
  /// Throws kInvalidArgument when it is already in the window.
  void AddLandmark(std::int64_t id, const Eigen::Vector3d& bearing_inverse_depth);
  /// Whether a landmark block is in the window.
  bool HasLandmark(std::int64_t id) const { return landmarks_.count(id) > 0; }
  /// Current inverse depths of the window's landmarks, by id.
  std::map<std::int64_t, double> Landmarks() const;
  /// Removes a landmark (from the graph too) and every factor on it.
  void RemoveLandmark(std::int64_t id);
  /// After a solve: removes landmark factors whose whitened residual norm exceeds
  /// `max_whitened_norm` (outliers), then landmarks whose inverse depth left
  /// [min_inverse_depth, max_inverse_depth] or that no other keyframe observes any more.
  /// Returns the number of factors removed; their costs go to `removed` when given.
  int PruneLandmarks(double max_whitened_norm, double min_inverse_depth, double max_inverse_depth,
                     std::vector<const ceres::CostFunction*>* removed = nullptr);
  /// Optimizes all blocks. `max_iterations` 0: the options' budget, max_iterations and
  /// max_solver_time_s. `max_iterations` > 0: that many iterations and no time limit (the
  /// options' max_solver_time_s is ignored), so the result does not depend on the machine's
  /// speed (the final batch, backends/estimator_finish.cpp).
  SolveReport Solve(int max_iterations = 0);
  /// The time limit of a Solve with an explicit iteration count, s (Ceres needs one).
  static constexpr double kNoTimeLimitS = 1e6;
  /// Marginalizes the oldest keyframe; returns its state at the time (nullopt when empty).
  /// Landmarks sharing a factor with it are marginalized with it
  /// (WindowOptions::landmark_marginalization "marginalize", VINS-Mono) or dropped with their
  /// factors ("drop").
  std::optional<core::NavState> MarginalizeOldest();

  /// Keyframes in the window.
  std::size_t size() const { return keyframes_.size(); }
  /// Whether a keyframe is in the window.
  bool Contains(std::int64_t id) const { return keyframes_.count(id) > 0; }
  /// A keyframe's current state; throws kInvalidArgument when not in the window.
  core::NavState State(std::int64_t id) const;
  /// Marginal covariance of a keyframe pose after the last Solve, tangent [dt (m), dphi (rad)];
  /// zero when not computed (WindowOptions::compute_covariance) or singular. Solve also writes
  /// it to the graph's keyframe record.
  core::Matrix6d Covariance(std::int64_t id) const;
  /// Joint covariance of the poses of keyframe `id` and the next one in the window after the
  /// last Solve, tangent [dt_a, dphi_a, dt_b, dphi_b]; nullptr when not computed or singular.
  const Eigen::Matrix<double, 12, 12>* PairCovariance(std::int64_t id) const {
    auto it = pair_covariances_.find(id);
    return it == pair_covariances_.end() ? nullptr : &it->second;
  }
  /// All states, oldest first, with their ids.
  std::vector<std::pair<std::int64_t, core::NavState>> States() const;
  /// A shared block's values (empty when absent).
  std::vector<double> SharedBlock(BlockKind kind) const;
  /// Factors currently in the window (the priors included).
  std::size_t num_factors() const { return factors_.size(); }
  /// Number of marginalizations done.
  int num_marginalized() const { return num_marginalized_; }
  /// The graph whose blocks the window optimizes.
  GraphState& graph() { return *graph_; }

 private:
  // A block's values when it is active in the window (shared blocks: when in the graph).
  double* Values(const BlockKey& key);
  int SizeOf(const BlockKey& key) const { return graph_->SizeOf(key); }
  bool IsPose(const BlockKey& key) const { return graph_->IsPose(key); }
  bool IsConstant(const BlockKey& key) const { return graph_->IsConstant(key); }
  void SchurCovariances(const std::set<BlockKey>& used);
  /// Drops the columns of constant blocks from a prior over `keys` (and those keys): the prior
  /// conditional on their values.
  void DropConstantColumns(factors::LinearizedPrior& prior, std::vector<BlockKey>& keys) const;
  std::vector<std::pair<std::int64_t, std::int64_t>> ConsecutivePairs(
      const std::set<BlockKey>& used) const;
  void PairCovarianceFrom(const ceres::Covariance& covariance,
                          const std::pair<std::int64_t, std::int64_t>& pair);
  void PullStates();

  WindowOptions options_;
  std::unique_ptr<GraphState> own_;  // when constructed without a graph
  GraphState* graph_ = nullptr;
  std::set<std::int64_t> keyframes_;  // active keyframe ids
  std::set<std::int64_t> landmarks_;  // active landmark ids
  std::vector<WindowFactor> factors_;
  std::map<std::int64_t, core::Matrix6d> covariances_;
  std::map<std::int64_t, Eigen::Matrix<double, 12, 12>> pair_covariances_;  // by the older id
  factors::PoseManifold pose_manifold_;
  int num_marginalized_ = 0;
};

}  // namespace fieldslam::backends
