#include "sim/dataset.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/geodesy.hpp"
#include "sim/dataset_files.hpp"
#include "sim/faults.hpp"
#include "sim/gnss_model.hpp"
#include "sim/imu_model.hpp"
#include "sim/lidar_model.hpp"
#include "sim/random.hpp"
#include "sim/scene.hpp"
#include "sim/sensor_runs.hpp"

namespace fieldslam::sim {

namespace {

void Report(const GenerateHooks& hooks, const std::string& stage, std::uint64_t done,
            std::uint64_t total) {
  if (hooks.progress) hooks.progress(stage, done, total);
}

}  // namespace

Flight PrepareFlight(const SimOptions& options_in) {
  Flight f;
  f.options = options_in;
  SimOptions& options = f.options;
  core::ValidateConfig(core::VisitOf(options), "sim options");
  CheckFaults(options.faults);
  if (options.trajectory.type == "auto") {
    options.trajectory.type = options.world == "canal"       ? "canal_follow"
                              : options.world == "forest"    ? "under_canopy"
                              : options.world == "far_field" ? "straight"
                                                             : "gantry";
  }
  f.enu = std::make_shared<const core::LocalEnuFrame>(core::Geodetic{
      options.origin.latitude_deg, options.origin.longitude_deg, options.origin.altitude_m});
  auto scene = std::make_shared<const Scene>(BuildScene(options, *f.enu));
  const double still = StillStart(options);
  const double moving = options.duration_s - still;
  const double ramp = std::min(3.0, 0.25 * moving);
  TrajectoryTiming timing;
  timing.duration_s = moving;
  timing.knot_interval_s = options.trajectory.knot_interval_s;
  timing.ramp_s = ramp;
  timing.gravity_mps2 = options.imu.gravity_mps2;
  timing.still_s = still;
  timing.yaw_swing_rad = options.trajectory.yaw_swing_deg * M_PI / 180.0;
  timing.yaw_swing_period_s = options.trajectory.yaw_swing_period_s;
  f.trajectory = std::make_shared<const Trajectory>(scene->route, timing);
  f.scene = std::move(scene);
  return f;
}

DatasetSummary GenerateDataset(const SimOptions& options_in, const std::string& dir,
                               const GenerateHooks& hooks) {
  Report(hooks, "world", 0, 1);
  const Flight flight = PrepareFlight(options_in);
  Report(hooks, "world", 1, 1);
  const SimOptions& options = flight.options;
  const core::LocalEnuFrame& enu = *flight.enu;
  const Scene& scene = *flight.scene;
  const Trajectory& trajectory = *flight.trajectory;
  DatasetSummary summary;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    core::ErrorLocation loc;
    loc.file = dir;
    throw core::Error(core::ErrorKind::kIo, loc,
                      "cannot create the output folder: " + ec.message());
  }
  SimConfigFile file{options};
  core::WriteFileAtomically(
      dir + "/config.yaml",
      core::WriteYaml(core::VisitOf(file), "Resolved configuration of fieldslam simulate"));

  const core::Timestamp t0 = options.start_time_ns;

  // IMU (its true biases go into the ground truth).
  ImuLog imu;
  if (options.imu.enabled) {
    Report(hooks, "imu", 0, 1);
    imu = SimulateImu(trajectory, options.imu, t0, StreamSeed(NoiseSeed(options), 200));
  }
  summary.groundtruth_poses = WriteGroundTruth(dir, options, trajectory, imu, scene, enu);
  if (options.imu.enabled) {
    ApplyImuFaults(options.faults, t0, &imu);  // after the ground truth: it stays complete
    WriteImu(dir, options.imu, imu);
    summary.imu_samples = imu.samples.size();
    Report(hooks, "imu", 1, 1);
  }
  if (options.gnss.enabled) {
    auto fixes = SimulateGnss(trajectory, options.gnss, *scene.world, enu, t0,
                              StreamSeed(NoiseSeed(options), 400));
    ApplyGnssFaults(options.faults, t0, enu, StreamSeed(NoiseSeed(options), 401), &fixes);
    WriteGnss(dir, options.gnss, fixes);
    summary.gnss_fixes = fixes.size();
  }
  if (options.lidar.enabled) RunLidar(dir, options, scene, trajectory, hooks, &summary);
  if (options.camera.enabled) RunCamera(dir, options, scene, trajectory, hooks, &summary);
  if (options.sonar.enabled) RunSonar(dir, options, scene, trajectory, &summary);
  hooks.logger->Info("simulate: wrote " + std::to_string(summary.lidar_scans) + " scans, " +
                     std::to_string(summary.camera_frames) + " stereo frames, " +
                     std::to_string(summary.imu_samples) + " IMU samples, " +
                     std::to_string(summary.gnss_fixes) + " GNSS fixes to " + dir);
  return summary;
}

std::string StampSeconds(std::int64_t ns) {
  const std::int64_t s = ns / 1'000'000'000, f = ns % 1'000'000'000;
  std::string frac = std::to_string(f < 0 ? -f : f);
  frac = std::string(9 - frac.size(), '0') + frac;
  return std::to_string(s) + "." + frac;
}

}  // namespace fieldslam::sim
