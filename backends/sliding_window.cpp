#include "backends/sliding_window.hpp"

#include <ceres/covariance.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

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

SlidingWindow::SlidingWindow(const WindowOptions& options) : options_(options) {}

void SlidingWindow::AddKeyframe(std::int64_t id, const core::NavState& state) {
  if (!keyframes_.empty() && id <= keyframes_.rbegin()->first)
    core::ThrowInvalidArgument("SlidingWindow: keyframe id " + std::to_string(id) +
                               " is not after the newest");
  Keyframe kf;
  kf.state = state;
  factors::PackPose(state.T_world_body, kf.pose.data());
  factors::PackSpeedBias(state, kf.speed_bias.data());
  keyframes_.emplace(id, kf);
}

void SlidingWindow::SetSharedBlock(BlockKind kind, const std::vector<double>& values,
                                   bool constant) {
  Shared& s = shared_[kind];
  s.values = values;
  s.constant = constant;
}

double* SlidingWindow::Values(const BlockKey& key) {
  switch (key.kind) {
    case BlockKind::kPose: {
      auto it = keyframes_.find(key.id);
      return it == keyframes_.end() ? nullptr : it->second.pose.data();
    }
    case BlockKind::kSpeedBias: {
      auto it = keyframes_.find(key.id);
      return it == keyframes_.end() ? nullptr : it->second.speed_bias.data();
    }
    default: {
      auto it = shared_.find(key.kind);
      return it == shared_.end() ? nullptr : it->second.values.data();
    }
  }
}

int SlidingWindow::SizeOf(const BlockKey& key) const {
  switch (key.kind) {
    case BlockKind::kPose:
      return factors::kPoseSize;
    case BlockKind::kSpeedBias:
      return factors::kSpeedBiasSize;
    default: {
      auto it = shared_.find(key.kind);
      return it == shared_.end() ? 0 : static_cast<int>(it->second.values.size());
    }
  }
}

bool SlidingWindow::IsPose(const BlockKey& key) const {
  return key.kind == BlockKind::kPose ||
         (key.kind == BlockKind::kAlignment && SizeOf(key) == factors::kPoseSize);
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
        if (key.kind != BlockKind::kPose && key.kind != BlockKind::kSpeedBias &&
            shared_.at(key.kind).constant)
          problem.SetParameterBlockConstant(values);
      }
      blocks.push_back(values);
    }
    problem.AddResidualBlock(f.cost.get(), f.loss.get(), blocks);
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = LinearSolverOf(options_.linear_solver);
  solver_options.max_num_iterations = max_iterations > 0 ? max_iterations : options_.max_iterations;
  solver_options.max_solver_time_in_seconds = options_.max_solver_time_s;
  solver_options.num_threads = options_.num_threads;
  solver_options.function_tolerance = options_.function_tolerance;
  solver_options.gradient_tolerance = 1e-4 * options_.function_tolerance;
  solver_options.parameter_tolerance = 1e-2 * options_.function_tolerance;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  if (max_iterations > 0) solver_options.max_solver_time_in_seconds = 1e6;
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
  if (options_.compute_covariance && report.usable) {
    // Marginal covariances of the window's poses in the tangent [dt, dphi] (0 when singular).
    ceres::Covariance::Options covariance_options;
    covariance_options.num_threads = options_.num_threads;
    ceres::Covariance covariance(covariance_options);
    std::vector<std::pair<const double*, const double*>> blocks;
    for (auto& [id, kf] : keyframes_)
      if (used.count({BlockKind::kPose, id})) blocks.emplace_back(kf.pose.data(), kf.pose.data());
    if (!blocks.empty() && covariance.Compute(blocks, &problem)) {
      for (auto& [id, kf] : keyframes_) {
        if (!used.count({BlockKind::kPose, id})) continue;
        Eigen::Matrix<double, 6, 6, Eigen::RowMajor> C;
        if (covariance.GetCovarianceBlockInTangentSpace(kf.pose.data(), kf.pose.data(), C.data()))
          covariances_[id] = C;
      }
    }
  }
  return report;
}

void SlidingWindow::PullStates() {
  for (auto& [id, kf] : keyframes_) {
    kf.state.T_world_body = factors::UnpackPose(kf.pose.data());
    kf.state.T_world_body.rotation.normalize();
    const Eigen::Map<const Eigen::Matrix<double, 9, 1>> sb(kf.speed_bias.data());
    kf.state.v_world = sb.head<3>();
    kf.state.gyro_bias = sb.segment<3>(3);
    kf.state.accel_bias = sb.tail<3>();
  }
}

std::optional<core::NavState> SlidingWindow::MarginalizeOldest() {
  if (keyframes_.empty()) return std::nullopt;
  const std::int64_t oldest = keyframes_.begin()->first;
  const auto touches = [oldest](const WindowFactor& f) {
    for (const BlockKey& k : f.blocks)
      if ((k.kind == BlockKind::kPose || k.kind == BlockKind::kSpeedBias) && k.id == oldest)
        return true;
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
    factors::ResidualTerm term;
    term.cost = f.cost.get();
    term.loss = f.loss.get();
    for (const BlockKey& k : f.blocks) {
      term.blocks.push_back(Values(k));
      const bool is_oldest =
          (k.kind == BlockKind::kPose || k.kind == BlockKind::kSpeedBias) && k.id == oldest;
      (is_oldest ? marginalized_keys : kept_keys).insert(k);
    }
    terms.push_back(std::move(term));
  }
  const core::NavState state = keyframes_.begin()->second.state;
  if (!terms.empty()) {
    const auto ref = [this](const BlockKey& k) {
      factors::BlockRef r;
      r.values = Values(k);
      r.ambient_size = SizeOf(k);
      r.type = IsPose(k) ? factors::BlockType::kPose : factors::BlockType::kEuclidean;
      return r;
    };
    std::vector<factors::BlockRef> marginalized, kept;
    for (const BlockKey& k : marginalized_keys) marginalized.push_back(ref(k));
    for (const BlockKey& k : kept_keys) kept.push_back(ref(k));
    if (!kept.empty()) {
      factors::LinearizedPrior prior =
          factors::Marginalize(terms, marginalized, kept, options_.marginalization_eigen_threshold);
      if (prior.J.rows() > 0) {
        WindowFactor f;
        f.cost = std::shared_ptr<ceres::CostFunction>(
            factors::MarginalizationPrior::Create(std::move(prior)));
        f.blocks.assign(kept_keys.begin(), kept_keys.end());
        f.source = "marginalization";
        remaining.push_back(std::move(f));
      }
    }
  }
  factors_ = std::move(remaining);
  keyframes_.erase(keyframes_.begin());
  ++num_marginalized_;
  return state;
}

core::Matrix6d SlidingWindow::Covariance(std::int64_t id) const {
  auto it = covariances_.find(id);
  return it == covariances_.end() ? core::Matrix6d::Zero() : it->second;
}

core::NavState SlidingWindow::State(std::int64_t id) const {
  auto it = keyframes_.find(id);
  if (it == keyframes_.end())
    core::ThrowInvalidArgument("SlidingWindow: keyframe " + std::to_string(id) + " not in window");
  return it->second.state;
}

std::vector<std::pair<std::int64_t, core::NavState>> SlidingWindow::States() const {
  std::vector<std::pair<std::int64_t, core::NavState>> out;
  for (const auto& [id, kf] : keyframes_) out.emplace_back(id, kf.state);
  return out;
}

std::vector<double> SlidingWindow::SharedBlock(BlockKind kind) const {
  auto it = shared_.find(kind);
  return it == shared_.end() ? std::vector<double>{} : it->second.values;
}

}  // namespace fieldslam::backends
