#pragma once
/// What `fieldslam run` writes into its output folder, from a finished run (RunRecord):
///
///   trajectory.tum         T_world_body per estimated pose (TUM: stamp s, tx ty tz qx qy qz qw)
///   trajectory_kitti.txt   KITTI datasets: one 3x4 row per input frame, T_cam0(first)_cam0(i)
///   trajectory_enu.tum     georeferenced runs: T_geo_body = T_geo_world T_world_body (TUM)
///   trajectory_wgs84.csv   ... with a WGS84 origin: stamp_s,latitude_deg,longitude_deg,altitude_m
///   trajectory_utm.csv     ... stamp_s,zone,hemisphere,easting_m,northing_m,altitude_m
///   timing.json            per module and measurement kind: count, total_ms, ms_per_item,
///                          median_ms (within 1 %), max_ms;
///                          stream duration, wall and CPU time, realtime factor, rate, peak RSS
///   diagnostics.json       the estimator's counters per module, keyframes, alignment
///   report.{json,md,html}  with ground truth: APE (SE(3)-aligned) and RPE (eval/report.hpp),
///                          and the mappers' layer figures (with the water layer's score)
///   point_map.*, water_*   the mappers' layers (mappers/, apps/run_layers.hpp)
///   run.log                every log record of the run (RunLog)
///   manifest.json          written first (status running) and last: status complete or
///                          interrupted, every file with its size and CRC-32 (io/manifest.hpp)
///
/// Every file is written atomically (core/atomic_file.hpp).

#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "apps/app_config.hpp"
#include "backends/estimator.hpp"
#include "core/counters.hpp"
#include "core/geodesy.hpp"
#include "core/logger.hpp"
#include "core/state.hpp"
#include "eval/report.hpp"
#include "io/dataset.hpp"
#include "io/map_file.hpp"

namespace fieldslam::apps {

/// A logger that forwards every record to the console's logger and keeps the records at info
/// and above for run.log; counts warnings and errors.
class RunLog : public core::Logger {
 public:
  explicit RunLog(core::LoggerPtr console) : console_(std::move(console)) {}
  void Write(core::LogLevel level, std::string_view message) override;
  /// Keeps a record for run.log at any level without printing it (the run's fatal error, which
  /// main.cpp prints; glog's records, which apps/glog_route prints at debug).
  void Keep(core::LogLevel level, std::string_view message);
  /// Warnings and errors so far.
  std::size_t warnings() const;
  /// Writes the records to `path` atomically.
  void Save(const std::string& path) const;

 private:
  core::LoggerPtr console_;
  mutable std::mutex mutex_;
  std::string text_;
  std::size_t warnings_ = 0;
};

/// Everything a finished run hands to the writers.
struct RunRecord {
  std::string command = "fieldslam run";      ///< Which command ran (report title, label).
  std::string config_path;                    ///< --config.
  std::string dataset_path;                   ///< --dataset.
  io::DatasetInfo info;                       ///< What the dataset holds.
  AppConfig config;                           ///< The resolved configuration.
  core::Trajectory trajectory;                ///< Estimator::Trajectory().
  std::size_t keyframes = 0;                  ///< Keyframes made.
  io::SavedMap map;                           ///< The keyframes and georeference (map.fsmap).
  std::vector<core::Timestamp> frame_stamps;  ///< Input frames (stereo, else LiDAR), in order.
  std::optional<frontends::GeoAlignment> geo_alignment;  ///< World-to-geo, when aligned.
  std::optional<core::Geodetic> geo_origin;              ///< WGS84 origin of the geo-frame.
  /// Estimator timing plus "dataset" (reading, per kind), by module and kind.
  std::map<std::string, std::map<std::string, backends::ModuleTiming>> timing;
  core::ModuleCounters diagnostics;                 ///< Estimator counters.
  std::map<std::string, std::size_t> measurements;  ///< Measurements of the stream per kind.
  std::optional<core::Timestamp> first_stamp_ns;    ///< First stamp of the stream.
  std::optional<core::Timestamp> last_stamp_ns;     ///< Last stamp of the stream.
  /// Ctrl-C stopped the reading after this stamp: the outputs hold the run up to it.
  std::optional<core::Timestamp> interrupted_at_ns;
  double read_s = 0.0;    ///< Wall time spent reading the dataset, s.
  double feed_s = 0.0;    ///< Wall time of Estimator::Feed over the stream (reading excluded), s.
  double finish_s = 0.0;  ///< Wall time of Estimator::Finish (final batch), s.
  double wall_s = 0.0;    ///< Wall time of reading and estimating, s.
  double cpu_s = 0.0;     ///< CPU time (user + system, all threads) of the same, s.
};

/// Poses of `trajectory` (sorted by stamp) at `stamps`: interpolated between neighbours,
/// held at the first/last pose outside its span; `held` counts those.
core::Trajectory SampleTrajectory(const core::Trajectory& trajectory,
                                  const std::vector<core::Timestamp>& stamps, std::size_t* held);

/// Writes trajectory.tum and, when they apply, trajectory_kitti.txt, trajectory_enu.tum,
/// trajectory_wgs84.csv and trajectory_utm.csv, and map.fsmap (io/map_file.hpp); returns the
/// paths written.
std::vector<std::string> WriteTrajectories(const std::filesystem::path& out, const RunRecord& r,
                                           core::Logger& logger);

/// timing.json's content.
std::string TimingJson(const RunRecord& r);
/// diagnostics.json's content (`warnings`: records at warning and above).
std::string DiagnosticsJson(const RunRecord& r, std::size_t warnings);

/// With ground truth: APE (SE(3)-aligned) and RPE of the run's trajectory (the per-frame KITTI
/// one for KITTI datasets), the report that run_job writes as report.{json,md,html} into `out`
/// (with the layers' sections). Nullopt without ground truth; an evaluation that fails (no
/// associated poses) is logged as a warning.
std::optional<eval::Report> EvaluateRun(const std::filesystem::path& out, const RunRecord& r,
                                        core::Logger& logger);

}  // namespace fieldslam::apps
