#pragma once
/// The evo-compatible command line of `fieldslam eval ape|rpe`, shared by the CLI and the tests
/// so that the tests exercise the CLI's own semantics.
///
///   ape {tum|kitti|euroc} REF EST [-a] [-s] [--align_origin] [--n_to_align N]
///       [-r full|trans_part|rot_part|angle_deg|angle_rad|point_distance]
///       [--t_max_diff S] [--t_offset S] [--save_results OUT.json]
///   rpe ... [-d DELTA] [-u f|m|d|r] [--delta_tol T] [--all_pairs] [--pairs_from_reference]
/// Defaults are evo's: -r trans_part, --t_max_diff 0.01, --t_offset 0, -d 1, -u f,
/// --delta_tol 0.1, all poses for alignment. With `euroc` the reference is an EuRoC csv and
/// the estimate TUM (as in evo); with `kitti` poses are paired by index.
/// Conflicts (rejected with a message naming the options): --align_origin with -a or -s,
/// --n_to_align without -a/-s, --t_max_diff/--t_offset with kitti, a non-integer -d with -u f.

#include <CLI/CLI.hpp>
#include <string>
#include <utility>

#include "core/logger.hpp"
#include "eval/evaluate.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::eval {

/// The parsed command line, in evo's vocabulary.
struct EvoCliOptions {
  std::string format = "tum";                ///< tum, kitti or euroc.
  std::string ref_path;                      ///< Reference file.
  std::string est_path;                      ///< Estimate file.
  bool align = false;                        ///< -a.
  bool correct_scale = false;                ///< -s.
  bool align_origin = false;                 ///< --align_origin.
  long n_to_align = -1;                      ///< --n_to_align (-1: all).
  std::string pose_relation = "trans_part";  ///< -r.
  double t_max_diff = 0.01;                  ///< --t_max_diff, s.
  double t_offset = 0.0;                     ///< --t_offset, s.
  bool time_options_given = false;           ///< --t_max_diff or --t_offset appeared.
  std::string save_results;                  ///< --save_results (JSON).
  double delta = 1.0;                        ///< -d (RPE).
  std::string delta_unit = "f";              ///< -u (RPE).
  double delta_tol = 0.1;                    ///< --delta_tol (RPE).
  bool all_pairs = false;                    ///< --all_pairs (RPE).
  bool pairs_from_reference = false;         ///< --pairs_from_reference (RPE).
  std::string report_dir;                    ///< --report DIR: JSON, Markdown and HTML reports.
  std::string ref_times;                     ///< --ref_times: KITTI times file of the reference.
  std::string est_times;                     ///< --est_times: KITTI times file of the estimate.
};

/// Registers the positionals and options of `ape` (metric kApe) or `rpe` on `cmd`.
void AddEvoOptions(CLI::App& cmd, EvoCliOptions& options, Metric metric);

/// Checks the combination and builds the evaluation options; throws core::Error
/// kInvalidArgument naming the conflicting options.
EvalOptions ToEvalOptions(const EvoCliOptions& options, Metric metric);

/// Reads REF and EST as the format says (euroc: csv reference, TUM estimate).
std::pair<io::TrajectoryTable, io::TrajectoryTable> LoadEvoInputs(
    const EvoCliOptions& options, const core::LoggerPtr& logger = core::NullLogger());
/// Reads REF alone (as LoadEvoInputs does).
io::TrajectoryTable LoadEvoReference(const EvoCliOptions& options,
                                     const core::LoggerPtr& logger = core::NullLogger());
/// Reads EST alone (as LoadEvoInputs does).
io::TrajectoryTable LoadEvoEstimate(const EvoCliOptions& options,
                                    const core::LoggerPtr& logger = core::NullLogger());

}  // namespace fieldslam::eval
