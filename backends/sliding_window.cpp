#include "backends/sliding_window.hpp"

#include <ceres/covariance.h>
#include <ceres/crs_matrix.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.hpp"
#include "factors/marginalization_prior.hpp"
#include "factors/parameter_layout.hpp"

namespace fieldslam::backends {

namespace {

ceres::LinearSolverType LinearSolverOf(const std::string& name) {
  if (name == "dense_qr") return ceres::DENSE_QR;
  if (name == "dense_normal_cholesky") return ceres::DENSE_NORMAL_CHOLESKY;
  if (name == "sparse_normal_cholesky") return ceres::SPARSE_NORMAL_CHOLESKY;
  if (name == "sparse_schur") return ceres::SPARSE_SCHUR;
  return ceres::DENSE_SCHUR;
}

}  // namespace

SlidingWindow::SlidingWindow(const WindowOptions& options)
    : options_(options), own_(std::make_unique<GraphState>()), graph_(own_.get()) {}

SlidingWindow::SlidingWindow(const WindowOptions& options, GraphState& graph)
    : options_(options), graph_(&graph) {}

void SlidingWindow::AddKeyframe(std::int64_t id, const core::NavState& state) {
  if (!keyframes_.empty() && id <= *keyframes_.rbegin())
    core::ThrowInvalidArgument("SlidingWindow: keyframe id " + std::to_string(id) +
                               " is not after the newest");
  if (graph_->HasKeyframe(id))
    graph_->SetState(id, state);
  else
    graph_->InsertKeyframe(id, state);
  keyframes_.insert(keyframes_.end(), id);
}

void SlidingWindow::SetSharedBlock(BlockKind kind, const std::vector<double>& values,
                                   bool constant) {
  graph_->SetSharedBlock(kind, values, constant);
}

double* SlidingWindow::Values(const BlockKey& key) {
  switch (key.kind) {
    case BlockKind::kPose:
    case BlockKind::kSpeedBias:
      return keyframes_.count(key.id) ? graph_->Values(key) : nullptr;
    case BlockKind::kLandmark:
      return landmarks_.count(key.id) ? graph_->Values(key) : nullptr;
    default:
      return graph_->Values(key);
  }
}

void SlidingWindow::AddLandmark(std::int64_t id, const Eigen::Vector3d& bearing_inverse_depth) {
  if (!landmarks_.insert(id).second)
    core::ThrowInvalidArgument("SlidingWindow: landmark " + std::to_string(id) +
                               " is already in the window");
  graph_->SetLandmark(id, bearing_inverse_depth);
}

std::map<std::int64_t, double> SlidingWindow::Landmarks() const {
  std::map<std::int64_t, double> out;
  for (std::int64_t id : landmarks_) out.emplace_hint(out.end(), id, graph_->Landmark(id)->z());
  return out;
}

void SlidingWindow::RemoveLandmark(std::int64_t id) {
  const BlockKey key{BlockKind::kLandmark, id};
  factors_.erase(std::remove_if(factors_.begin(), factors_.end(),
                                [&key](const WindowFactor& f) {
                                  return std::find(f.blocks.begin(), f.blocks.end(), key) !=
                                         f.blocks.end();
                                }),
                 factors_.end());
  landmarks_.erase(id);
  graph_->RemoveLandmark(id);
}

int SlidingWindow::PruneLandmarks(double max_whitened_norm, double min_inverse_depth,
                                  double max_inverse_depth,
                                  std::vector<const ceres::CostFunction*>* removed_costs) {
  if (landmarks_.empty()) return 0;
  int removed = 0;
  std::map<std::int64_t, int> observations;  // factors with a pose besides the landmark
  std::vector<WindowFactor> kept;
  kept.reserve(factors_.size());
  for (WindowFactor& f : factors_) {
    const auto lm = std::find_if(f.blocks.begin(), f.blocks.end(),
                                 [](const BlockKey& k) { return k.kind == BlockKind::kLandmark; });
    if (lm == f.blocks.end()) {
      kept.push_back(std::move(f));
      continue;
    }
    const bool has_pose = std::any_of(f.blocks.begin(), f.blocks.end(),
                                      [](const BlockKey& k) { return k.kind == BlockKind::kPose; });
    std::vector<const double*> blocks;
    for (const BlockKey& k : f.blocks) blocks.push_back(Values(k));
    Eigen::VectorXd r(f.cost->num_residuals());
    const bool ok = f.cost->Evaluate(blocks.data(), r.data(), nullptr) && r.allFinite();
    if (!ok || r.norm() > max_whitened_norm) {
      ++removed;
      if (removed_costs) removed_costs->push_back(f.cost.get());
      continue;
    }
    if (has_pose) observations[lm->id] += 1;
    kept.push_back(std::move(f));
  }
  factors_ = std::move(kept);
  std::vector<std::int64_t> gone;
  for (const auto& [id, rho] : Landmarks()) {
    if (!std::isfinite(rho) || rho < min_inverse_depth || rho > max_inverse_depth ||
        observations[id] == 0)
      gone.push_back(id);
  }
  for (std::int64_t id : gone) {
    const std::size_t before = factors_.size();
    RemoveLandmark(id);
    removed += static_cast<int>(before - factors_.size());
  }
  return removed;
}

void SlidingWindow::AddFactor(WindowFactor factor) {
  const auto& sizes = factor.cost->parameter_block_sizes();
  if (sizes.size() != factor.blocks.size())
    core::ThrowInvalidArgument("SlidingWindow: factor from " + factor.source + " names " +
                               std::to_string(factor.blocks.size()) + " blocks, its cost has " +
                               std::to_string(sizes.size()));
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    if (Values(factor.blocks[i]) == nullptr || SizeOf(factor.blocks[i]) != sizes[i])
      core::ThrowInvalidArgument("SlidingWindow: factor from " + factor.source + " block " +
                                 std::to_string(i) + " is not in the window or has a wrong size");
  }
  factors_.push_back(std::move(factor));
}

SolveReport SlidingWindow::Solve(int max_iterations) {
  SolveReport report;
  pair_covariances_.clear();
  if (factors_.empty()) return report;
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.enable_fast_removal = false;
  ceres::Problem problem(problem_options);
  std::set<BlockKey> used;
  for (WindowFactor& f : factors_) {
    std::vector<double*> blocks;
    for (const BlockKey& key : f.blocks) {
      double* values = Values(key);
      if (used.insert(key).second) {
        problem.AddParameterBlock(values, SizeOf(key), IsPose(key) ? &pose_manifold_ : nullptr);
        if (IsConstant(key)) problem.SetParameterBlockConstant(values);
      }
      blocks.push_back(values);
    }
    problem.AddResidualBlock(f.cost.get(), f.loss.get(), blocks);
  }
  bool any_landmark = false;
  for (const BlockKey& key : used) any_landmark |= key.kind == BlockKind::kLandmark;
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = LinearSolverOf(options_.linear_solver);
  // The options' budget (iterations and max_solver_time_s), or an explicit iteration count with
  // no time limit (Solve's contract, sliding_window.hpp: the final batch must not depend on the
  // machine's speed; Ceres has no "unlimited", so kNoTimeLimitS).
  const bool explicit_iterations = max_iterations > 0;
  solver_options.max_num_iterations =
      explicit_iterations
          ? max_iterations
          : (any_landmark ? options_.landmark_max_iterations : options_.max_iterations);
  solver_options.max_solver_time_in_seconds =
      explicit_iterations ? kNoTimeLimitS : options_.max_solver_time_s;
  solver_options.num_threads = options_.num_threads;
  solver_options.function_tolerance = options_.function_tolerance;
  solver_options.initial_trust_region_radius = options_.initial_trust_region_radius;
  solver_options.gradient_tolerance = 1e-4 * options_.function_tolerance;
  solver_options.parameter_tolerance = 1e-2 * options_.function_tolerance;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  // Landmarks (inverse depths) are eliminated first by the Schur solvers.
  const bool schur = solver_options.linear_solver_type == ceres::DENSE_SCHUR ||
                     solver_options.linear_solver_type == ceres::SPARSE_SCHUR;
  if (any_landmark && schur) {
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (const BlockKey& key : used)
      ordering->AddElementToGroup(Values(key), key.kind == BlockKind::kLandmark ? 0 : 1);
    solver_options.linear_solver_ordering = ordering;
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  report.iterations = static_cast<int>(summary.iterations.size());
  report.solve_ms = summary.total_time_in_seconds * 1e3;
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.usable = summary.IsSolutionUsable();
  report.message = summary.message;
  PullStates();
  covariances_.clear();
  pair_covariances_.clear();
  if (options_.compute_covariance && report.usable && any_landmark) {
    SchurCovariances(used);
  }
  if (options_.compute_covariance && report.usable && !any_landmark) {
    // Marginal covariances of the window's poses in the tangent [dt, dphi] (0 when singular).
    ceres::Covariance::Options covariance_options;
    covariance_options.num_threads = options_.num_threads;
    ceres::Covariance covariance(covariance_options);
    std::vector<std::pair<const double*, const double*>> blocks;
    for (std::int64_t id : keyframes_) {
      const double* pose = Values({BlockKind::kPose, id});
      if (used.count({BlockKind::kPose, id})) blocks.emplace_back(pose, pose);
    }
    const auto pairs = ConsecutivePairs(used);
    for (const auto& [a, b] : pairs)
      blocks.emplace_back(Values({BlockKind::kPose, a}), Values({BlockKind::kPose, b}));
    if (!blocks.empty() && covariance.Compute(blocks, &problem)) {
      for (std::int64_t id : keyframes_) {
        if (!used.count({BlockKind::kPose, id})) continue;
        const double* pose = Values({BlockKind::kPose, id});
        Eigen::Matrix<double, 6, 6, Eigen::RowMajor> C;
        if (covariance.GetCovarianceBlockInTangentSpace(pose, pose, C.data())) covariances_[id] = C;
      }
      for (const auto& pair : pairs) PairCovarianceFrom(covariance, pair);
    }
  }
  for (std::int64_t id : keyframes_) graph_->SetCovariance(id, Covariance(id));
  return report;
}

void SlidingWindow::PullStates() {
  for (std::int64_t id : keyframes_) graph_->PullState(id);
}

std::size_t SlidingWindow::RemoveFactors(
    const std::vector<std::shared_ptr<ceres::CostFunction>>& costs) {
  const std::size_t before = factors_.size();
  factors_.erase(std::remove_if(factors_.begin(), factors_.end(),
                                [&costs](const WindowFactor& f) {
                                  return std::find(costs.begin(), costs.end(), f.cost) !=
                                         costs.end();
                                }),
                 factors_.end());
  return before - factors_.size();
}

void SlidingWindow::DropConstantColumns(factors::LinearizedPrior& prior,
                                        std::vector<BlockKey>& keys) const {
  if (prior.J.rows() == 0 ||
      std::none_of(keys.begin(), keys.end(), [this](const BlockKey& k) { return IsConstant(k); }))
    return;
  factors::LinearizedPrior reduced;
  reduced.r0 = prior.r0;
  reduced.num_dropped = prior.num_dropped;
  std::vector<BlockKey> reduced_keys;
  std::vector<Eigen::Index> columns;
  Eigen::Index offset = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const int n = prior.blocks[i].TangentSize();
    if (!IsConstant(keys[i])) {
      reduced.blocks.push_back(prior.blocks[i]);
      reduced_keys.push_back(keys[i]);
      for (int c = 0; c < n; ++c) columns.push_back(offset + c);
    }
    offset += n;
  }
  reduced.J.resize(prior.J.rows(), static_cast<Eigen::Index>(columns.size()));
  for (std::size_t c = 0; c < columns.size(); ++c)
    reduced.J.col(static_cast<Eigen::Index>(c)) = prior.J.col(columns[c]);
  prior = std::move(reduced);
  keys = std::move(reduced_keys);
}

std::optional<core::NavState> SlidingWindow::MarginalizeOldest() {
  if (keyframes_.empty()) return std::nullopt;
  const std::int64_t oldest = *keyframes_.begin();
  pair_covariances_.erase(oldest);
  const auto is_oldest = [oldest](const BlockKey& k) {
    return (k.kind == BlockKind::kPose || k.kind == BlockKind::kSpeedBias) && k.id == oldest;
  };
  // Landmarks sharing a factor with the oldest keyframe go with it.
  std::set<BlockKey> leaving;
  for (const WindowFactor& f : factors_)
    if (std::any_of(f.blocks.begin(), f.blocks.end(), is_oldest))
      for (const BlockKey& k : f.blocks)
        if (k.kind == BlockKind::kLandmark) leaving.insert(k);
  const bool drop_landmarks = options_.landmark_marginalization == "drop";
  const auto touches = [&](const WindowFactor& f) {
    for (const BlockKey& k : f.blocks)
      if (is_oldest(k) || leaving.count(k)) return true;
    return false;
  };
  std::vector<factors::ResidualTerm> terms;
  std::set<BlockKey> marginalized_keys, kept_keys;
  std::vector<WindowFactor> remaining;
  for (WindowFactor& f : factors_) {
    if (!touches(f)) {
      remaining.push_back(std::move(f));
      continue;
    }
    const bool on_landmark = std::any_of(f.blocks.begin(), f.blocks.end(),
                                         [&](const BlockKey& k) { return leaving.count(k) > 0; });
    if (drop_landmarks && on_landmark) continue;  // its information is discarded
    factors::ResidualTerm term;
    term.cost = f.cost.get();
    term.loss = f.loss.get();
    for (const BlockKey& k : f.blocks) {
      term.blocks.push_back(Values(k));
      (is_oldest(k) || leaving.count(k) ? marginalized_keys : kept_keys).insert(k);
    }
    terms.push_back(std::move(term));
  }
  const core::NavState state = graph_->Keyframe(oldest).state;
  if (!terms.empty()) {
    const auto ref = [this](const BlockKey& k) {
      factors::BlockRef r;
      r.values = Values(k);
      r.ambient_size = SizeOf(k);
      r.type = IsPose(k) ? factors::BlockType::kPose : factors::BlockType::kEuclidean;
      return r;
    };
    // Calibrated extrinsics are known: the prior is conditional on them and their Jacobians are
    // never formed. Other constant blocks (the GNSS alignment once held, a fixed clock offset)
    // stay in the Schur complement and lose their columns after it (DropConstantColumns): the
    // eigen-directions dropped as unobservable are then those of all the blocks together, as
    // the GNSS flights need (conditioned on the held alignment, a long IMU gap diverged;
    // docs/experiments.md, 2026-12-25).
    std::vector<factors::BlockRef> marginalized, kept;
    std::vector<const double*> held;
    std::vector<BlockKey> prior_keys;
    for (const BlockKey& k : marginalized_keys) marginalized.push_back(ref(k));
    for (const BlockKey& k : kept_keys) {
      if (k.kind == BlockKind::kExtrinsics && IsConstant(k)) {
        held.push_back(Values(k));
      } else {
        kept.push_back(ref(k));
        prior_keys.push_back(k);
      }
    }
    if (!kept.empty()) {
      factors::LinearizedPrior prior = factors::Marginalize(
          terms, marginalized, kept, options_.marginalization_eigen_threshold, held);
      DropConstantColumns(prior, prior_keys);
      if (prior.J.rows() > 0 && !prior_keys.empty()) {
        WindowFactor f;
        f.cost = std::shared_ptr<ceres::CostFunction>(
            factors::MarginalizationPrior::Create(std::move(prior)));
        f.blocks = std::move(prior_keys);
        f.source = "marginalization";
        remaining.push_back(std::move(f));
      }
    }
  }
  factors_ = std::move(remaining);
  keyframes_.erase(keyframes_.begin());
  // The landmarks' last values stay in the graph: the global solves start from them.
  for (const BlockKey& k : leaving) landmarks_.erase(k.id);
  ++num_marginalized_;
  return state;
}

core::Matrix6d SlidingWindow::Covariance(std::int64_t id) const {
  auto it = covariances_.find(id);
  return it == covariances_.end() ? core::Matrix6d::Zero() : it->second;
}

core::NavState SlidingWindow::State(std::int64_t id) const {
  if (!keyframes_.count(id))
    core::ThrowInvalidArgument("SlidingWindow: keyframe " + std::to_string(id) + " not in window");
  return graph_->Keyframe(id).state;
}

std::vector<std::pair<std::int64_t, core::NavState>> SlidingWindow::States() const {
  std::vector<std::pair<std::int64_t, core::NavState>> out;
  out.reserve(keyframes_.size());
  for (std::int64_t id : keyframes_) out.emplace_back(id, graph_->Keyframe(id).state);
  return out;
}

std::vector<double> SlidingWindow::SharedBlock(BlockKind kind) const {
  return graph_->SharedBlock(kind);
}

}  // namespace fieldslam::backends
