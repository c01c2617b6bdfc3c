#pragma once
/// A sweep plan (`fieldslam sweep --plan PLAN.yaml`, docs/EXPERIMENTS.md): a base config,
/// datasets (recorded folders, or simulated ones generated from a sim config), a grid over
/// config keys or an explicit list of variants, and repeats. Parsing checks every key and value
/// against the config schema and every dataset before any run starts; a mistake is a
/// core::Error kConfig naming the plan's file and line.
///
///   base_config: ../configs/lidar_only.yaml      # paths relative to the plan's folder
///   datasets:
///     - name: kitti00
///       path: ../../shared/data/kitti_scans
///       ground_truth: ../../shared/data/kitti_gt/poses/00.txt   # else the dataset's own
///       set: [dataset.kitti.scan_rate_hz=10]                   # evaluation, reading options
///     - name: canal
///       simulate: ../configs/sim_canal_small.yaml
///       simulate_set: [sim.duration_s=20]
///   grid:                                        # or variants: [{key: value, ...}, ...]
///     lidar.source_voxel_m: [0.5, 1.0]
///     backend.window_size: [5, 10]
///   repeats: 2                                   # simulated datasets with sim.seed 1..2
///   threads: 1                                   # per run (0: leave the config's)

#include <string>
#include <vector>

namespace fieldslam::apps::sweep {

/// One dataset of the plan.
struct PlanDataset {
  std::string name;                       ///< Unique, [A-Za-z0-9_.-].
  std::string path;                       ///< Recorded folder (absolute); empty when simulated.
  std::string simulate;                   ///< Sim config (absolute); empty when recorded.
  std::string ground_truth;               ///< Ground-truth file (absolute); empty: the dataset's.
  std::vector<std::string> set;           ///< key=value for its runs (ground truth, evaluation).
  std::vector<std::string> simulate_set;  ///< key=value for `fieldslam simulate`.
  int line = 0;                           ///< Where it is in the plan.
};

/// One point of the grid (or one listed variant): key=value overrides, in the plan's key order.
struct PlanVariant {
  std::vector<std::pair<std::string, std::string>> values;  ///< key, YAML value text.
};

/// A parsed, checked plan.
struct Plan {
  std::string file;         ///< The plan's path.
  std::string base_config;  ///< Absolute.
  std::vector<PlanDataset> datasets;
  std::vector<std::string> varied_keys;  ///< The grid's (or variants') keys, in order.
  std::vector<PlanVariant> variants;     ///< The grid's product, last key fastest.
  int repeats = 1;                       ///< Simulated datasets: sim.seed 1..repeats.
  int threads = 1;                       ///< Threads per run (0: the config's).
};

/// Reads and checks `path`; throws core::Error kConfig (the plan's file:line) or kNotFound.
Plan ReadPlan(const std::string& path);

/// The --set overrides that keep a run on `threads` threads (empty for 0).
std::vector<std::string> ThreadOverrides(int threads);

}  // namespace fieldslam::apps::sweep
