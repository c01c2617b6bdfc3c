// The estimator's global graph: online solves on the worker, their revisions of the past, and
// the final batch as the last global solve (backends/estimator.hpp, backends/global_graph.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "backends/constraint_makers.hpp"
#include "backends/estimator.hpp"
#include "backends/factor_builder.hpp"
#include "backends/variance_components.hpp"
#include "core/error.hpp"
#include "core/units.hpp"

namespace fieldslam::backends {

namespace {

// The job's keyframes (all of its copy, oldest first) with their stamps.
std::vector<std::pair<std::int64_t, core::Timestamp>> JobKeyframes(GlobalSolveJob& job) {
  std::vector<std::pair<std::int64_t, core::Timestamp>> all;
  all.reserve(job.state.size());
  for (const auto& [stamp, id] : job.state.IdsByStamp()) {
    job.keyframes.push_back(id);
    all.emplace_back(id, stamp);
  }
  return all;
}

}  // namespace

void Estimator::AddGnssToJob(GlobalSolveJob& job,
                             const std::vector<std::pair<std::int64_t, core::Timestamp>>& all,
                             bool extrapolate) const {
  job.with_alignment = graph_.alignment() && graph_.alignment()->in_window;
  if (!job.with_alignment) return;
  // The window may hold the alignment; the global graph estimates what the settings free.
  const frontends::GeoAlignment a = *graph_.GeoAlignment();
  job.alignment = a;
  job.state.SetSharedBlock(BlockKind::kAlignment, AlignmentValues(a), !a.estimate_alignment);
  job.state.SetSharedBlock(BlockKind::kTimeOffset, {a.time_offset_s}, !a.estimate_time_offset);
  if (a.estimate_scale) job.state.SetSharedBlock(BlockKind::kGeoScale, {a.scale}, false);
  for (const auto& c : graph_.archive_positions()) {
    const auto bracket = BracketPosition(all, c.stamp_ns + core::FromSeconds(a.time_offset_s),
                                         extrapolate, !a.estimate_time_offset);
    if (bracket) job.factors.push_back(MakePositionFactor(c, *bracket, a, window_options_));
  }
}

GlobalSolveJob Estimator::PrepareGlobalSolve(int max_iterations) {
  GlobalSolveJob job;
  job.state = graph_.CopyForSolve();
  job.max_iterations = max_iterations;
  job.trigger_keyframe = graph_.Newest().id;
  AddGnssToJob(job, JobKeyframes(job), true);
  job.factors.insert(job.factors.end(), graph_.archive().begin(), graph_.archive().end());
  landmarks_.BatchFactors(job.landmarks, job.factors);
  return job;
}

GlobalSolveJob Estimator::PreparePoseGraphSolve() {
  // Every keyframe: the summary edges of those that left the window, and the window's own
  // relative poses as its last solve knows them (a loop inside the window is in those).
  GlobalSolveJob job;
  job.state = graph_.CopyPosesForSolve(graph_.Newest().id);
  job.max_iterations = window_options_.global_graph.max_iterations;
  job.trigger_keyframe = graph_.Newest().id;
  AddGnssToJob(job, JobKeyframes(job), false);
  job.factors = graph_.pose_graph();
  const auto states = window_.States();
  for (std::size_t i = 0; i + 1 < states.size(); ++i)
    job.factors.push_back(WindowEdge(states[i].first, states[i + 1].first));
  return job;
}

bool Estimator::GlobalSolveDue() const {
  const GlobalGraphOptions& o = window_options_.global_graph;
  if (!o.online || window_.num_marginalized() == 0) return false;  // no past to revise yet
  if (o.on_loop_closure && !loops_pending_.empty()) return true;
  if (o.every_keyframes > 0 && keyframes_since_global_ >= o.every_keyframes) return true;
  if (o.gnss_trigger_m > 0.0 && graph_.alignment() && graph_.alignment()->in_window) {
    const Eigen::Vector3d t = graph_.GeoAlignment()->T_geo_world.translation;
    return !alignment_at_global_ || (t - *alignment_at_global_).norm() > o.gnss_trigger_m;
  }
  return false;
}

void Estimator::UpdateGlobalGraph() {
  if (!window_options_.global_graph.online) return;
  if (auto result = global_.TakeResult()) ApplyGlobalResult(*result);
  keyframes_since_global_ += 1;
  if (!GlobalSolveDue() || global_.busy()) return;
  const auto t0 = std::chrono::steady_clock::now();
  const GlobalGraphOptions& o = window_options_.global_graph;
  GlobalSolveJob job =
      o.pose_graph ? PreparePoseGraphSolve() : PrepareGlobalSolve(o.max_iterations);
  if (!global_.Submit(std::move(job), window_options_)) return;  // a result not taken yet
  Time("backend", "global_prepare",
       std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  counts_.Add("global_solves_started");
  loops_pending_.clear();
  keyframes_since_global_ = 0;
  if (graph_.alignment() && graph_.alignment()->in_window)
    alignment_at_global_ = graph_.GeoAlignment()->T_geo_world.translation;
}

void Estimator::WaitForGlobalGraph() {
  // Until nothing is due: a loop that came while the worker was busy gets its solve too.
  for (int round = 0; round < 2; ++round) {
    global_.WaitIdle();
    if (auto result = global_.TakeResult()) ApplyGlobalResult(*result);
    if (!GlobalSolveDue()) return;
    keyframes_since_global_ -= 1;  // UpdateGlobalGraph counts a keyframe; this is none
    UpdateGlobalGraph();
  }
}

void Estimator::ApplyGlobalResult(const GlobalSolveResult& result) {
  Time("backend", "global_solve", result.wall_ms);
  if (!result.report.usable) {
    counts_.Add("global_solves_unusable");
    logger_->Warn("backend: online global solve (" + std::to_string(result.keyframes) +
                  " keyframes) not usable: " + result.report.message);
    return;
  }
  if (window_.size() == 0) return;
  // Keyframes that left the window take the global pose; the window's keyframes are placed by
  // the correction where the window meets the solved past (the newest solved keyframe that left
  // it), so the published trajectory has no seam there.
  const std::int64_t oldest_in_window = window_.States().front().first;
  std::optional<std::int64_t> junction;
  for (std::int64_t id = 0; id <= result.trigger_keyframe && id < oldest_in_window; ++id) {
    if (!result.state.HasKeyframe(id)) continue;
    graph_.SetGlobalPose(id, result.state.Keyframe(id).state.T_world_body);
    junction = id;
  }
  if (!junction) return;
  graph_.SetWindowCorrection(result.state.Keyframe(*junction).state.T_world_body *
                             graph_.Keyframe(*junction).state.T_world_body.Inverse());
  std::vector<core::KeyframePose> revised;
  const GlobalGraphOptions& o = window_options_.global_graph;
  const double tolerance_rad = core::DegToRad(o.revision_tolerance_deg);
  for (std::int64_t id = 0; id <= *junction; ++id) {
    if (!graph_.HasKeyframe(id)) continue;
    if (auto p = graph_.Publication(id, false, false, o.revision_tolerance_m, tolerance_rad)) {
      p->final = true;
      revised.push_back(*p);
    }
  }
  counts_.Add("global_solves_applied");
  counts_.Add("global_revisions", static_cast<double>(revised.size()));
  if (!revised.empty()) bus_.Publish(revised);
  Publish(false);
}

std::optional<GlobalSolveResult> Estimator::SolveBatch(std::vector<WindowFactor>* factors) {
  GlobalSolveJob job = PrepareGlobalSolve(window_options_.batch_max_iterations);
  variance_.Apply(job.factors);
  if (factors) *factors = job.factors;
  GlobalSolveResult r = GlobalGraph::Solve(std::move(job), window_options_);
  counts_.Add("batch_iterations", r.report.iterations);
  if (!r.report.usable) {
    logger_->Warn("backend: final batch solve not usable (" + r.report.message +
                  "); keeping the previous estimates");
    return std::nullopt;
  }
  graph_.Commit(r.state);
  return r;
}

bool Estimator::RunBatch() {
  const auto t0 = std::chrono::steady_clock::now();
  const std::optional<frontends::GeoAlignment> alignment = graph_.GeoAlignment();
  const int passes = alignment && alignment->estimate_time_offset ? 3 : 1;
  std::vector<WindowFactor> factors;
  std::optional<GlobalSolveResult> r;
  for (int pass = 0; pass < passes; ++pass) {
    // The graph takes the result only when it is usable.
    // The factors are kept only for the variance components (a copy of every factor).
    r = SolveBatch(window_options_.variance_components ? &factors : nullptr);
    if (!r) return false;
  }
  if (window_options_.variance_components)
    EstimateVarianceComponents(std::move(factors), std::move(r->state));
  Time("backend", "batch",
       std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  return true;
}

void Estimator::EstimateVarianceComponents(std::vector<WindowFactor> factors, GraphState state) {
  const int max_solves = window_options_.variance_components_max_iterations;
  for (int solves = 0;; ++solves) {
    std::vector<VarianceGroupEstimate> groups;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      groups = EstimateVarianceGroups(state, factors, window_options_.variance_components_hold);
      Time(
          "backend", "variance_components",
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    } catch (const core::Error& e) {
      logger_->Warn(std::string("backend: variance components not estimated (") + e.what() +
                    "); the batch keeps the weights it had");
      return;
    }
    const bool converged =
        LargestVarianceChange(groups) < window_options_.variance_components_tolerance;
    if (converged || solves >= max_solves) {
      NoteVarianceComponents(groups, solves, converged);
      return;
    }
    variance_.Update(groups);
    std::optional<GlobalSolveResult> r = SolveBatch(&factors);
    if (!r) return;
    state = std::move(r->state);
  }
}

void Estimator::NoteVarianceComponents(const std::vector<VarianceGroupEstimate>& last, int solves,
                                       bool converged) {
  counts_.Set("variance_components_solves", solves);
  counts_.Set("variance_components_converged", converged ? 1.0 : 0.0);
  for (const std::string& held : window_options_.variance_components_hold) {
    if (std::none_of(last.begin(), last.end(),
                     [&held](const VarianceGroupEstimate& g) { return g.group == held; }))
      logger_->Warn("backend.variance_components_hold: '" + held +
                    "' is no factor group of this run; ignored");
  }
  std::string text;
  for (const VarianceGroupEstimate& g : last) {
    std::string key = g.group;
    std::replace(key.begin(), key.end(), ' ', '_');
    const auto it = variance_.factors().find(g.group);
    const double sigma_factor = std::sqrt(it == variance_.factors().end() ? 1.0 : it->second);
    counts_.Set("variance_sigma_factor_" + key, sigma_factor);
    counts_.Set("variance_redundancy_" + key, g.redundancy);
    counts_.Set("variance_residuals_" + key, g.residuals);
    counts_.Set("variance_last_factor_" + key, g.variance_factor);
    char line[256];
    std::snprintf(line, sizeof(line), "%s%s sigma x%.3f (redundancy %.1f of %d rows%s)",
                  text.empty() ? "" : ", ", g.group.c_str(), sigma_factor, g.redundancy,
                  g.residuals,
                  g.held                          ? ", held"
                  : g.redundancy < kMinRedundancy ? ", too few: not estimated"
                                                  : "");
    text += line;
  }
  logger_->Info("backend: variance components after " + std::to_string(solves) +
                " re-weighted batch solve(s)" + (converged ? "" : " (not converged)") + ": " +
                (text.empty() ? "no factor groups" : text));
}

}  // namespace fieldslam::backends
