// `fieldslam demo [--out DIR] [--set key=value ...]`: the main job on an embedded default, no
// download needed. Writes the embedded experiment (apps/demo_config.hpp) as DIR/demo.yaml,
// simulates its canal flight (sim/) into DIR/dataset and runs the estimator over it exactly as
// `fieldslam run --config DIR/demo.yaml --dataset DIR/dataset --out DIR` does (apps/run_job.hpp):
// the trajectories, config.yaml, timing, diagnostics, the report against the simulator's
// ground truth and run.log land in DIR.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apps/app_config.hpp"
#include "apps/commands.hpp"
#include "apps/demo_config.hpp"
#include "apps/interrupt.hpp"
#include "apps/run_job.hpp"
#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "io/manifest.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"

namespace fieldslam::apps {

namespace {

struct DemoArgs {
  std::string out = "out/demo";
  std::vector<std::string> sets;
};

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

[[noreturn]] void ThrowIo(const std::filesystem::path& path, const std::string& what) {
  core::ErrorLocation loc;
  loc.file = path.string();
  throw core::Error(core::ErrorKind::kIo, loc, what);
}

/// Clears DIR/dataset when it holds a simulated dataset (an earlier demo's: its scans would
/// otherwise outlive a shorter flight); refuses to touch a folder of anything else.
void ClearOldDataset(const std::filesystem::path& dataset, core::Logger& log) {
  std::error_code ec;
  if (!std::filesystem::exists(dataset, ec)) return;
  const bool simulated = std::filesystem::exists(dataset / io::kManifestName, ec) ||
                         (std::filesystem::exists(dataset / "mav0", ec) &&
                          std::filesystem::exists(dataset / "groundtruth.tum", ec));
  if (!simulated) {
    ThrowIo(dataset,
            "exists and is not a simulated dataset; the demo writes its dataset there (choose "
            "another --out)");
  }
  std::filesystem::remove_all(dataset, ec);
  if (ec) ThrowIo(dataset, "cannot remove the earlier demo's dataset: " + ec.message());
  log.Info("removed the earlier demo's dataset " + dataset.string());
}

/// Simulates the experiment's `sim` section into `dataset`, with a progress line per stage.
sim::DatasetSummary Simulate(const std::string& config,
                             const std::vector<core::ConfigOverride>& overrides,
                             const std::string& dataset, Console& console) {
  const sim::SimOptions options = sim::LoadSimOptions(config, overrides);
  return GenerateWithProgress(options, dataset, "demo: simulate", "fieldslam demo", true, console);
}

void Demo(const DemoArgs& args, Console& console) {
  const auto start = std::chrono::steady_clock::now();
  const std::filesystem::path dir(args.out);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) ThrowIo(dir, "cannot create the output folder: " + ec.message());

  const std::string config = (dir / "demo.yaml").string();
  core::WriteFileAtomically(config, kDemoConfigYaml);
  std::vector<core::ConfigOverride> overrides;
  for (const auto& s : args.sets) overrides.push_back(core::ParseOverride(s));
  // The whole experiment loads strictly before anything is simulated (a bad --set fails now).
  {
    AppConfig check;
    core::LoadYamlFile(config, overrides, core::VisitOf(check));
  }

  const std::filesystem::path dataset_dir = dir / "dataset";
  ClearOldDataset(dataset_dir, *console.logger());
  const std::string dataset = dataset_dir.string();
  const auto sim_start = std::chrono::steady_clock::now();
  const sim::DatasetSummary summary = Simulate(config, overrides, dataset, console);
  const double sim_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sim_start).count();
  console.Out("fieldslam demo: simulated the canal flight into " + dataset + " in " +
              Fixed(sim_s, 1) + " s (" + std::to_string(summary.lidar_scans) + " LiDAR scans, " +
              std::to_string(summary.imu_samples) + " IMU samples, " +
              std::to_string(summary.gnss_fixes) + " GNSS fixes, ground truth and canal layers)");

  RunJob job;
  job.config = config;
  job.dataset = dataset;
  job.out = args.out;
  job.sets = args.sets;
  job.command = "fieldslam demo";
  const RunResult result = RunEstimator(job, console);
  PrintRunSummary(job, result, console);
  if (result.record.interrupted_at_ns) {
    throw Interrupted("demo interrupted; " + args.out + " holds the estimate up to then");
  }
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  console.Out("  demo finished in " + Fixed(total_s, 1) + " s (simulation " + Fixed(sim_s, 1) +
              " s, estimation " + Fixed(result.record.wall_s, 1) + " s)");
  console.Out("  experiment: " + config + ", simulated dataset: " + dataset);
  console.Out("  report: " + (dir / "report.html").string() + " (also report.md, report.json)");
}

}  // namespace

void AddDemoCommand(CLI::App& app, Console& console) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "The main job on an embedded default, no data needed: simulate a UAV flight along a 600 m "
      "irrigation canal (LiDAR, IMU, GNSS, ground truth), run the LiDAR-inertial + GNSS "
      "estimator over it as `fieldslam run` does, and write the trajectory, diagnostics, timing "
      "and the evaluation report (APE, RPE, KITTI drift)");
  cmd->add_option("-o,--out", args->out, "Output folder (default out/demo; files are replaced)");
  cmd->add_option("--set", args->sets,
                  "Override one option of the embedded experiment, key=value with the full key, "
                  "e.g. --set sim.duration_s=60 (repeatable)");
  cmd->footer(
      "Writes into --out: demo.yaml (the embedded experiment), dataset/ (the simulated flight "
      "and its ground truth), and the outputs of `fieldslam run`: trajectory.tum, "
      "trajectory_enu.tum, trajectory_wgs84.csv, trajectory_utm.csv, map.fsmap, config.yaml, "
      "timing.json, "
      "diagnostics.json, report.json/md/html, run.log.");
  cmd->callback([args, &console] {
    const InterruptScope interrupts;
    Demo(*args, console);
  });
}

}  // namespace fieldslam::apps
