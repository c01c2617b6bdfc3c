#pragma once
/// The vocabulary of the backend's solvers: parameter blocks named by kind and id, factors on
/// named blocks, and the outcome of a solve (graph_state.hpp owns the blocks, sliding_window.hpp
/// and the global solves optimize them).

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fieldslam::backends {

/// What a parameter block is. kLandmark: a stereo landmark, anchor bearing and inverse
/// depth (3, id = landmark id);
/// kExtrinsics: the stereo camera in the body [t q] (7, shared, normally constant).
enum class BlockKind {
  kPose,
  kSpeedBias,
  kAlignment,
  kTimeOffset,
  kLandmark,
  kExtrinsics,
  kGeoScale
};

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
  bool loop_closure = false;                  ///< A loop closure's relative pose.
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

}  // namespace fieldslam::backends
