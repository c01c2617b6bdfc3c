#pragma once
/// A sweep's results: one row per run, read back from the sweep folder alone (sweep.json and
/// each runs/ID folder: exit_status, report.json, timing.json, config.yaml, stdout.txt), so
/// that runs made anywhere (GNU parallel, a Slurm array) give the same table as a local
/// sweep (`fieldslam sweep collect DIR`); and the tables written from the rows
/// (results.csv / .md / .html).

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fieldslam::apps::sweep {

/// One run's row.
struct RunRow {
  std::string id;
  std::size_t variant = 0;                                  ///< 1-based.
  std::vector<std::pair<std::string, std::string>> values;  ///< The varied keys' values.
  std::string dataset;
  int seed = 0;
  /// "ok", "failed" (nonzero exit; `error` says why), or "missing" (no complete result).
  std::string status = "missing";
  int exit_status = -1;
  std::string error;                       ///< The run's error line when it failed.
  std::optional<double> ape_rmse_m;        ///< APE (translation, aligned as the config says).
  std::optional<double> rpe_rmse_m;        ///< RPE (translation).
  std::optional<double> kitti_t_pct;       ///< KITTI drift, translation %.
  std::optional<double> kitti_r_deg_100m;  ///< KITTI drift, rotation deg / 100 m.
  std::map<std::string, double> layers;    ///< Layer metrics ("water.mean_width_error_m").
  std::optional<double> ms_per_frame;      ///< Wall time per frame (LiDAR scan or stereo frame).
  std::optional<double> wall_s, cpu_s, peak_rss_mib;
  std::string config_sha256;  ///< Of the run's resolved config.yaml.
  std::string version, git_commit;
};

/// The rows of the sweep folder `dir`, in the manifest's order; throws kNotFound without
/// sweep.json and kInput for a malformed one (naming it).
std::vector<RunRow> Collect(const std::string& dir, nlohmann::json* manifest = nullptr);

/// results.csv, results.md and results.html into `dir`; returns the paths written.
std::vector<std::string> WriteTables(const std::string& dir, const std::vector<RunRow>& rows,
                                     const nlohmann::json& manifest);

}  // namespace fieldslam::apps::sweep
