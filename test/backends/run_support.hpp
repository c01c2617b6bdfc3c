#pragma once
// Runs the estimator over a dataset folder with a config file, as `fieldslam run` does, for the
// backend tests (header-only test support).
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "backends/estimator.hpp"
#include "core/config.hpp"
#include "eval/evaluate.hpp"
#include "eval/kitti_drift.hpp"
#include "frontends/builtin_frontends.hpp"
#include "io/dataset.hpp"
#include "io/trajectory_io.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"
#include "test/support/files.hpp"
#include "test/support/flight_cache.hpp"

namespace fieldslam::test {

/// The shipped configs folder, with a trailing slash.
inline const std::string& Configs() {
  static const std::string dir = std::string(FIELDSLAM_TEST_SOURCE_DIR) + "/../configs/";
  return dir;
}

/// A simulated dataset from a shipped sim config, `adjust`ed, from the flight cache under the
/// build tree (test/support/flight_cache.hpp; never in the repository): generated once per
/// test run and shared by every test process asking for the same options (read-only).
/// `name` only names the flight in the cache's message.
inline std::string GenerateFlight(const std::string& sim_config, const std::string& name,
                                  const std::function<void(sim::SimOptions&)>& adjust) {
  sim::SimOptions o = sim::LoadSimOptions(Configs() + sim_config);
  adjust(o);
  return CachedFlight(o, name);
}

/// The estimator's counters per module as plain maps (what the tests read with count/at).
template <class ModuleCounters>
std::map<std::string, std::map<std::string, double>> CountersAsMaps(const ModuleCounters& all) {
  std::map<std::string, std::map<std::string, double>> out;
  for (const auto& [module, counters] : all)
    for (const auto& [key, value] : counters) out[module][key] = value;
  return out;
}

/// What a run leaves behind.
struct ConfigRun {
  core::Trajectory trajectory;
  std::vector<backends::KeyframeRecord> keyframes;
  std::shared_ptr<core::MemoryLogger> log = std::make_shared<core::MemoryLogger>();
  std::map<std::string, std::map<std::string, double>> diagnostics;
  std::map<std::string, std::map<std::string, backends::ModuleTiming>> timing;
};

/// When RunConfig calls its hook: before the first measurement, and before Finish.
enum class RunPhase { kStart, kFinishing };
/// Called with the estimator at each RunPhase: a test subscribes to the PoseBus and reads what
/// it saw online.
using EstimatorHook = std::function<void(backends::Estimator&, RunPhase)>;

/// What a PoseBus subscriber saw before the stream ended: the newest revision of every keyframe,
/// after the online global graph was brought up to date (Estimator::WaitForGlobalGraph).
struct OnlinePoses {
  std::map<std::int64_t, core::KeyframePose> poses;
  /// The window's own estimates of the keyframes before Finish (what each keyframe was when it
  /// left the window; the online global graph never writes them): the estimate without it.
  core::Trajectory window_estimates;
  std::shared_ptr<core::PoseSubscription> mailbox;
  EstimatorHook Hook() {
    return [this](backends::Estimator& e, RunPhase phase) {
      if (phase == RunPhase::kStart) {
        mailbox = e.pose_bus().Subscribe();
        return;
      }
      e.WaitForGlobalGraph();
      for (const core::KeyframePose& p : mailbox->Poll()) poses[p.id] = p;
      for (const backends::KeyframeRecord& r : e.Keyframes())
        window_estimates.push_back({r.state.stamp_ns, r.state.T_world_body});
    };
  }
  /// The keyframes as a trajectory, and how many were revised after they left the window.
  core::Trajectory Trajectory() const {
    core::Trajectory out;
    for (const auto& [id, p] : poses) out.push_back({p.stamp_ns, p.T_world_body});
    return out;
  }
  int RevisedAfterLeavingTheWindow() const {
    int n = 0;
    for (const auto& [id, p] : poses) n += p.revision >= 1 && p.final ? 1 : 0;
    return n;
  }
};

/// Runs `config` (+ overrides) on `dataset`; `keep` may change a measurement or drop it (return
/// false); the stream ends at the first measurement `stop` is true for.
inline ConfigRun RunConfig(const std::string& config, const std::string& dataset,
                           const std::vector<core::ConfigOverride>& overrides = {},
                           const std::function<bool(core::Measurement&)>& keep = {},
                           const EstimatorHook& hook = {},
                           const std::function<bool(const core::Measurement&)>& stop = {}) {
  ConfigRun run;
  const auto eo =
      core::LoadConfigSection<backends::EstimatorOptions>(config, "estimator", overrides);
  const auto wo = core::LoadConfigSection<backends::WindowOptions>(config, "backend", overrides);
  const auto dataset_options =
      core::LoadConfigSection<io::DatasetOptions>(config, "dataset", overrides);
  frontends::FrontendSetup setup;
  setup.load_section = [&](const std::string& section, const core::VisitFn& visit) {
    core::LoadYamlSection(config, section, overrides, visit);
  };
  setup.calibration = io::InspectDataset(dataset, dataset_options).calibration;
  setup.window_size = wo.window_size;
  setup.logger = run.log;
  backends::Estimator estimator(
      eo, wo, frontends::DefaultFrontendRegistry().CreateAll(eo.frontends, setup), run.log);
  auto source = io::OpenDataset(dataset, dataset_options, run.log);
  if (hook) hook(estimator, RunPhase::kStart);
  while (auto m = source->Next()) {
    if (stop && stop(*m)) break;
    if (keep && !keep(*m)) continue;
    estimator.Feed(*m);
  }
  if (hook) hook(estimator, RunPhase::kFinishing);
  estimator.Finish();
  run.trajectory = estimator.Trajectory();
  run.keyframes = estimator.Keyframes();
  run.diagnostics = CountersAsMaps(estimator.Diagnostics());
  run.timing = estimator.timing();
  return run;
}

/// APE (SE(3)-aligned) and KITTI-metric drift of an estimate against a dataset's
/// groundtruth.tum: what the simulated-flight tests score.
struct TrajectoryScore {
  eval::EvalResult ape;        ///< Per-pose errors, positions and statistics.
  double drift_percent = 0.0;  ///< Mean translational drift over `drift_lengths_m`, %.
};

inline TrajectoryScore ScoreAgainstGroundTruth(const std::string& dataset,
                                               const core::Trajectory& est,
                                               const std::vector<double>& drift_lengths_m) {
  const io::TrajectoryTable gt = io::ReadTum(dataset + "/groundtruth.tum");
  const io::TrajectoryTable table = io::FromTrajectory(est, "est");
  eval::EvalOptions o;
  o.alignment.mode = eval::AlignmentMode::kSE3;
  TrajectoryScore s;
  s.ape = eval::Evaluate(gt, table, o);
  const auto aligned = eval::AssociateAndAlign(gt, table, o);
  eval::KittiDriftOptions d;
  d.lengths_m = drift_lengths_m;
  s.drift_percent = eval::ComputeKittiDrift(*aligned.ref, aligned.est, d).t_drift_percent;
  return s;
}

}  // namespace fieldslam::test
