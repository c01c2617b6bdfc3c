#pragma once
/// `fieldslam simulate` as a library call: builds the world, flies the trajectory, simulates
/// every enabled sensor and writes the dataset (layout in docs/SIMULATOR.md).

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "core/geodesy.hpp"
#include "core/logger.hpp"
#include "sim/scene.hpp"
#include "sim/sim_options.hpp"
#include "sim/trajectory.hpp"

namespace fieldslam::sim {

/// Progress and logging hooks; all called on the calling thread.
struct GenerateHooks {
  /// Called with a stage name ("lidar"), items done and the stage's total.
  std::function<void(const std::string& stage, std::uint64_t done, std::uint64_t total)> progress;
  core::LoggerPtr logger = core::NullLogger();  ///< Receives warnings and stage summaries.
};

/// What was written.
struct DatasetSummary {
  std::size_t imu_samples = 0;        ///< Rows of imu0/data.csv.
  std::size_t gnss_fixes = 0;         ///< Rows of gnss0/data.csv.
  std::size_t lidar_scans = 0;        ///< Files in lidar0/data.
  std::size_t lidar_points = 0;       ///< Points over all scans.
  std::size_t camera_frames = 0;      ///< Stereo frames.
  std::size_t sonar_readings = 0;     ///< Rows of sonar0/data.csv.
  std::size_t groundtruth_poses = 0;  ///< Rows of groundtruth.tum.
  double water_return_rate = 0.0;     ///< Returned / hit water rays over the run.
};

/// The world and the trajectory of a simulation, without writing anything (what
/// GenerateDataset flies; benches stream sensors from it straight into an estimator).
struct Flight {
  SimOptions options;                              ///< Resolved (trajectory.type "auto" replaced).
  std::shared_ptr<const core::LocalEnuFrame> enu;  ///< The ENU frame at options.origin.
  std::shared_ptr<const Scene> scene;              ///< World, route, layers.
  std::shared_ptr<const Trajectory> trajectory;    ///< Body motion from t = 0 s.
};

/// Validates the options and builds the flight. Throws core::Error kConfig for bad options.
Flight PrepareFlight(const SimOptions& options);

/// Generates the dataset into `dir` (created; existing files of the same names are replaced).
/// Writes DIR/config.yaml with the resolved options. Throws core::Error (kConfig for bad
/// options, kIo for write failures).
DatasetSummary GenerateDataset(const SimOptions& options, const std::string& dir,
                               const GenerateHooks& hooks = {});

/// Seconds of a stamp as exact decimal text ("1700000000.005000000").
std::string StampSeconds(std::int64_t ns);

}  // namespace fieldslam::sim
