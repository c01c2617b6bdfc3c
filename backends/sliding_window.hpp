#pragma once
/// The sliding window: keyframe states in one Ceres problem, with Schur-complement
/// marginalization of the oldest keyframe into a prior.
///
/// The window's states live in one ordered container (`keyframes_`, by id = time order),
/// mutated in one place each: AddKeyframe inserts, Solve writes the optimized values,
/// MarginalizeOldest erases. Parameter blocks (factors/parameter_layout.hpp): per keyframe a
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
#include "core/state.hpp"
#include "factors/pose_manifold.hpp"

namespace fieldslam::backends {

/// What a parameter block is. kLandmark: an inverse depth (1, id = landmark id);
/// kExtrinsics: the stereo camera in the body [t q] (7, shared, normally constant).
enum class BlockKind { kPose, kSpeedBias, kAlignment, kTimeOffset, kLandmark, kExtrinsics };

/// Names one parameter block of the window.
struct BlockKey {
  BlockKind kind = BlockKind::kPose;
  std::int64_t id = 0;  ///< Keyframe or landmark id (0 for the shared blocks).
  bool operator<(const BlockKey& o) const { return kind != o.kind ? kind < o.kind : id < o.id; }
  bool operator==(const BlockKey& o) const { return kind == o.kind && id == o.id; }
};

/// A factor of the window: a cost on named blocks (shared ownership: the estimator also keeps
/// it for the final batch).
struct WindowFactor {
  std::shared_ptr<ceres::CostFunction> cost;  ///< Residual and Jacobians.
  std::shared_ptr<ceres::LossFunction> loss;  ///< Robust loss, or null.
  std::vector<BlockKey> blocks;               ///< In the cost's parameter order.
  std::string source;                         ///< "imu", "gnss", "prior", ...
};

/// The outcome of one solve.
struct SolveReport {
  int iterations = 0;         ///< LM iterations.
  double solve_ms = 0.0;      ///< Wall time of Ceres, ms.
  double initial_cost = 0.0;  ///< Cost before.
  double final_cost = 0.0;    ///< Cost after.
  bool usable = false;        ///< Ceres reported a usable solution.
  std::string message;        ///< Ceres' termination message.
};

/// Keyframe states + factors + marginalization prior.
class SlidingWindow {
 public:
  explicit SlidingWindow(const WindowOptions& options);

  /// Adds a keyframe (ids must increase).
  void AddKeyframe(std::int64_t id, const core::NavState& state);
  /// Sets a shared block's values (creating it); `constant` blocks are never optimized.
  void SetSharedBlock(BlockKind kind, const std::vector<double>& values, bool constant);
  /// Adds a factor; every block it names must exist. Throws kInvalidArgument otherwise.
  void AddFactor(WindowFactor factor);
  /// Adds an inverse-depth landmark block (ids unique). Throws kInvalidArgument when present.
  void AddLandmark(std::int64_t id, double inverse_depth);
  /// Whether a landmark block is in the window.
  bool HasLandmark(std::int64_t id) const { return landmarks_.count(id) > 0; }
  /// Current inverse depths of the landmarks, by id.
  const std::map<std::int64_t, double>& Landmarks() const { return landmarks_; }
  /// Removes a landmark and every factor on it.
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
  /// zero when not computed (WindowOptions::compute_covariance) or singular.
  core::Matrix6d Covariance(std::int64_t id) const;
  /// All states, oldest first, with their ids.
  std::vector<std::pair<std::int64_t, core::NavState>> States() const;
  /// A shared block's values (empty when absent).
  std::vector<double> SharedBlock(BlockKind kind) const;
  /// Factors currently in the window (the priors included).
  std::size_t num_factors() const { return factors_.size(); }
  /// Number of marginalizations done.
  int num_marginalized() const { return num_marginalized_; }

 private:
  struct Keyframe {
    core::NavState state;  // stamp and, after Solve, the optimized values
    std::array<double, 7> pose{};
    std::array<double, 9> speed_bias{};
  };
  struct Shared {
    std::vector<double> values;
    bool constant = false;
  };
  double* Values(const BlockKey& key);
  int SizeOf(const BlockKey& key) const;
  bool IsPose(const BlockKey& key) const;
  bool IsConstant(const BlockKey& key) const;
  void SchurCovariances(const std::set<BlockKey>& used);
  void PullStates();

  WindowOptions options_;
  std::map<std::int64_t, Keyframe> keyframes_;
  std::map<BlockKind, Shared> shared_;
  std::map<std::int64_t, double> landmarks_;  // inverse depths, by landmark id
  std::vector<WindowFactor> factors_;
  std::map<std::int64_t, core::Matrix6d> covariances_;
  factors::PoseManifold pose_manifold_;
  int num_marginalized_ = 0;
};

}  // namespace fieldslam::backends
