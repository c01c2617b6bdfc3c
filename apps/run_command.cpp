// `fieldslam run --config C --dataset D --out O [--set key=value ...]`: runs the estimator of
// the config's frontends over a dataset and writes the trajectories, the resolved config,
// timing, diagnostics, the evaluation against ground truth and the log into O/
// (apps/run_outputs.hpp lists the files).
#include <memory>
#include <string>

#include "apps/commands.hpp"
#include "apps/run_job.hpp"
#include "frontends/builtin_frontends.hpp"

namespace fieldslam::apps {

void AddRunCommand(CLI::App& app, Console& console) {
  auto args = std::make_shared<RunJob>();
  std::string frontends;
  for (const auto& [name, doc] : frontends::DefaultFrontendRegistry().Names())
    frontends += (frontends.empty() ? "" : ", ") + name;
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
      "Exit codes: 0 ok, 2 bad command line, 3 config error (unknown key or frontend), 4 bad "
      "input data or no pose estimated, 5 config or dataset not found, 6 read/write failure.");
  cmd->callback([args, &console] {
    const RunResult result = RunEstimator(*args, console);
    PrintRunSummary(*args, result, console);
  });
}

}  // namespace fieldslam::apps
