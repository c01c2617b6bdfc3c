// `fieldslam simulate`: writes a synthetic EuRoC-style dataset with ground truth (sim/).
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/interrupt.hpp"
#include "apps/output_folder.hpp"
#include "core/config.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"

namespace fieldslam::apps {

sim::DatasetSummary GenerateWithProgress(const sim::SimOptions& options, const std::string& dir,
                                         const std::string& label, const std::string& command,
                                         bool overwrite, Console& console) {
  const OutputFolder folder(dir, command, {"config.yaml", "groundtruth.tum"}, overwrite,
                            "the output folder holds a dataset: pass --overwrite to replace it",
                            *console.logger());
  std::unique_ptr<Progress> progress;
  std::string stage;
  sim::GenerateHooks hooks;
  hooks.logger = console.logger();
  hooks.progress = [&](const std::string& s, std::uint64_t done, std::uint64_t total) {
    if (s != stage) {
      if (progress) progress->Finish();
      stage = s;
      progress = std::make_unique<Progress>(console, label + " " + s, total,
                                            s == "lidar"    ? "scans"
                                            : s == "camera" ? "frames"
                                                            : "steps");
    }
    progress->Update(done);
    // Between batches, on this thread: the files of the batches so far stay, marked.
    if (InterruptRequested()) throw Interrupted("simulation interrupted in its " + s + " stage");
  };
  try {
    const sim::DatasetSummary summary = sim::GenerateDataset(options, dir, hooks);
    if (progress) progress->Finish();
    folder.Finish("complete");
    return summary;
  } catch (const Interrupted& e) {
    folder.Finish("interrupted", e.what());
    throw Interrupted(std::string(e.what()) + "; " + dir +
                      " is incomplete (manifest.json: interrupted) and will not be read");
  } catch (const std::exception& e) {
    folder.Finish("failed", e.what());
    throw;
  }
}

void AddSimulateCommand(CLI::App& app, Console& console) {
  struct Args {
    std::string config;
    std::string out;
    std::vector<std::string> sets;
    double duration_s = 0.0;
    bool no_camera = false;
    bool overwrite = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Write a synthetic dataset (canal, forest, crop field or a stereo far field) with LiDAR,\n"
      "stereo + labels, IMU, GNSS and sonar in EuRoC/ASL layout, plus ground truth (trajectory in\n"
      "TUM, map layers).\n"
      "Same seed and config give the same bytes. Layout: docs/SIMULATOR.md.\n"
      "Example: fieldslam simulate --config configs/sim_canal.yaml --out /tmp/canal");
  cmd->add_option("-c,--config", args->config,
                  "YAML file with a 'sim' section (configs/sim_*.yaml); defaults: 60 s canal")
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", args->out, "Output folder (created)")->required();
  cmd->add_option("--set", args->sets, "Override a key, e.g. --set sim.seed=3 (repeatable)");
  cmd->add_option("--duration", args->duration_s, "Recording length, s (overrides sim.duration_s)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-camera", args->no_camera, "Skip the stereo camera and labels (fast)");
  cmd->add_flag("--overwrite", args->overwrite,
                "Replace a dataset already in --out (an earlier simulation's files are cleared)");
  cmd->callback([args, &console] {
    std::vector<core::ConfigOverride> overrides;
    for (const auto& s : args->sets) overrides.push_back(core::ParseOverride(s));
    if (args->duration_s > 0.0) {
      overrides.push_back({"sim.duration_s", std::to_string(args->duration_s)});
    }
    if (args->no_camera) overrides.push_back({"sim.camera.enabled", "false"});
    sim::SimOptions options;
    if (args->config.empty()) {
      core::LoadYamlText("{}", "defaults", overrides,
                         [&options](core::ConfigVisitor& v) { v.Section("sim", options, ""); });
    } else {
      options = sim::LoadSimOptions(args->config, overrides);
    }
    const auto start = std::chrono::steady_clock::now();
    std::string command = "fieldslam simulate" +
                          (args->config.empty() ? "" : " --config " + args->config) + " --out " +
                          args->out;
    for (const auto& s : args->sets) command += " --set " + s;
    if (args->duration_s > 0.0) command += " --duration " + std::to_string(args->duration_s);
    if (args->no_camera) command += " --no-camera";
    const InterruptScope interrupts;
    const sim::DatasetSummary summary =
        GenerateWithProgress(options, args->out, "simulate", command, args->overwrite, console);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    console.Out("world " + options.world + ", seed " + std::to_string(options.seed) + ", " +
                std::to_string(options.duration_s) + " s -> " + args->out);
    console.Out("  imu samples      " + std::to_string(summary.imu_samples));
    console.Out("  gnss fixes       " + std::to_string(summary.gnss_fixes));
    console.Out("  lidar scans      " + std::to_string(summary.lidar_scans) + " (" +
                std::to_string(summary.lidar_points) + " points, water return rate " +
                std::to_string(summary.water_return_rate) + ")");
    console.Out("  stereo frames    " + std::to_string(summary.camera_frames));
    console.Out("  sonar readings   " + std::to_string(summary.sonar_readings));
    console.Out("  groundtruth      " + std::to_string(summary.groundtruth_poses) + " poses");
    console.Out("  time             " + std::to_string(elapsed) + " s");
  });
}

}  // namespace fieldslam::apps
