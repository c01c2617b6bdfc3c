// `fieldslam run --config C --dataset D --out O [--set key=value ...]`: runs the estimator of
// the config's frontends over a dataset and writes the trajectories, the resolved config,
// timing, diagnostics, the evaluation against ground truth and the log into O/
// (apps/run_outputs.hpp lists the files).
#include <memory>
#include <string>

#include "apps/commands.hpp"
#include "apps/interrupt.hpp"
#include "apps/run_job.hpp"
#include "frontends/builtin_frontends.hpp"
#include "mappers/mapper_registry.hpp"

namespace fieldslam::apps {

void AddRunCommand(CLI::App& app, Console& console) {
  auto args = std::make_shared<RunJob>();
  // The frontends and mappers as registered (a new one is listed without touching this file).
  std::string frontends, frontend_docs, mapper_docs;
  for (const auto& [name, doc] : frontends::DefaultFrontendRegistry().Names()) {
    frontends += (frontends.empty() ? "" : ", ") + name;
    frontend_docs += "\n  " + name + ": " + doc;
  }
  for (const auto& [name, doc] : mappers::DefaultMapperRegistry().Names())
    mapper_docs += "\n  " + name + ": " + doc;
  CLI::App* cmd = app.add_subcommand(
      "run", "Run the estimator over a dataset (the config's estimator.frontends, of " + frontends +
                 ") and write the trajectory (TUM, KITTI, ENU, WGS84, UTM), the resolved "
                 "config, timing, diagnostics, the mappers' layers and, with ground truth, the "
                 "APE/RPE report into the output folder");
  cmd->add_option("-c,--config", args->config, "Experiment YAML (e.g. configs/sim_imu_gnss.yaml)")
      ->required();
  cmd->add_option("-d,--dataset", args->dataset,
                  "Dataset folder: EuRoC/ASL mav0 (or its parent; also simulated datasets), a "
                  "KITTI sequence, or a scan folder")
      ->required();
  cmd->add_option("-o,--out", args->out, "Output folder (created; files are replaced)")->required();
  cmd->add_option("--set", args->sets,
                  "Override one option, key=value with the full key, e.g. "
                  "--set backend.window_size=20 (repeatable; applied after the file)");
  cmd->footer(
      "Outputs in --out: trajectory.tum (stamp_s tx ty tz qx qy qz qw, T_world_body); "
      "trajectory_kitti.txt (KITTI datasets, one 3x4 row per frame); trajectory_enu.tum, "
      "trajectory_wgs84.csv, trajectory_utm.csv (georeferenced runs); map.fsmap (keyframes, "
      "georeference); config.yaml; "
      "timing.json; diagnostics.json; report.json/md/html (with ground truth); run.log.\n"
      "Example:\n"
      "  fieldslam simulate --config configs/sim_canal_small.yaml --out /tmp/canal \\\n"
      "      --set sim.lidar.enabled=false --set sim.camera.enabled=false\n"
      "  fieldslam run --config configs/sim_imu_gnss.yaml --dataset /tmp/canal --out /tmp/run\n"
      "Frontends (estimator.frontends):" +
      frontend_docs + "\nMappers (mapping.mappers):" + mapper_docs + "\n" +
      ExitCodesHelp(
          {{kExitConfig, "config error (unknown key, frontend or mapper; value out of range)"},
           {kExitInput, "bad input data or no pose estimated"},
           {kExitNotFound, "config, dataset or saved map not found"},
           {kExitNumerical, "numerical failure (degenerate input)"}}) +
      " The error is also the last line of run.log once the output folder exists.");
  cmd->callback([args, &console] {
    const InterruptScope interrupts;
    const RunResult result = RunEstimator(*args, console);
    PrintRunSummary(*args, result, console);
    if (result.record.interrupted_at_ns) {
      throw Interrupted("run interrupted; " + args->out +
                        " holds the estimate up to then (manifest.json: interrupted)");
    }
  });
}

}  // namespace fieldslam::apps
