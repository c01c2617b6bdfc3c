#include "apps/eval_cli/evo_cli.hpp"

#include <cmath>
#include <utility>

#include "core/error.hpp"

namespace fieldslam::eval {

void AddEvoOptions(CLI::App& cmd, EvoCliOptions& o, Metric metric) {
  cmd.add_option("format", o.format, "Trajectory format: tum, kitti or euroc (evo's subcommand)")
      ->required()
      ->check(CLI::IsMember({"tum", "kitti", "euroc"}));
  cmd.add_option("ref_file", o.ref_path, "Reference trajectory file")->required();
  cmd.add_option("est_file", o.est_path, "Estimated trajectory file")->required();
  cmd.add_flag("-a,--align", o.align, "Align the estimate with SE(3) Umeyama");
  cmd.add_flag("-s,--correct_scale", o.correct_scale,
               "Correct the scale (Sim(3) Umeyama with -a, scale only without)");
  cmd.add_flag("--align_origin", o.align_origin,
               "Align the first estimated pose with the first reference pose");
  cmd.add_option("--n_to_align", o.n_to_align,
                 "Use only the first N associated poses for Umeyama alignment (default: all)");
  cmd.add_option("-r,--pose_relation", o.pose_relation,
                 "Pose relation: full, trans_part, rot_part, angle_deg, angle_rad, "
                 "point_distance (default trans_part)")
      ->check(CLI::IsMember(
          {"full", "trans_part", "rot_part", "angle_deg", "angle_rad", "point_distance"}));
  cmd.add_option("--t_max_diff", o.t_max_diff,
                 "Maximum time difference for associating stamps, s (default 0.01)")
      ->each([&o](const std::string&) { o.time_options_given = true; });
  cmd.add_option("--t_offset", o.t_offset,
                 "Constant time offset added to the estimate's stamps, s (default 0)")
      ->each([&o](const std::string&) { o.time_options_given = true; });
  cmd.add_option("--save_results", o.save_results,
                 "Write the result (stats, alignment, per-pose errors) to this JSON file");
  cmd.add_option("--report", o.report_dir,
                 "Write report.json, report.md and report.html (SVG plots) into this folder");
  cmd.add_option("--ref_times", o.ref_times, "KITTI: times file of the reference (s per line)");
  cmd.add_option("--est_times", o.est_times, "KITTI: times file of the estimate (s per line)");
  if (metric == Metric::kRpe) {
    cmd.add_option("-d,--delta", o.delta, "Delta between the poses of a pair (default 1)");
    cmd.add_option("-u,--delta_unit", o.delta_unit,
                   "Unit of delta: f frames, m meters, d degrees, r radians (default f)")
        ->check(CLI::IsMember({"f", "m", "d", "r"}));
    cmd.add_option("--delta_tol", o.delta_tol,
                   "Relative tolerance of delta for all-pairs modes (default 0.1)");
    cmd.add_flag("--all_pairs", o.all_pairs, "Use all pairs instead of consecutive pairs");
    cmd.add_flag("--pairs_from_reference", o.pairs_from_reference,
                 "Select the pairs on the reference instead of the estimate");
  }
}

EvalOptions ToEvalOptions(const EvoCliOptions& o, Metric metric) {
  if (o.align_origin && (o.align || o.correct_scale)) {
    core::ThrowInvalidArgument(std::string("--align_origin conflicts with ") +
                               (o.align ? "-a/--align" : "-s/--correct_scale") +
                               ": choose Umeyama alignment or origin alignment, not both");
  }
  if (o.n_to_align != -1 && !(o.align || o.correct_scale)) {
    core::ThrowInvalidArgument("--n_to_align needs -a/--align or -s/--correct_scale");
  }
  if (o.n_to_align == 0 || o.n_to_align < -1) {
    core::ThrowInvalidArgument("--n_to_align must be a positive number of poses");
  }
  if (o.format == "kitti" && o.time_options_given) {
    core::ThrowInvalidArgument(
        "--t_max_diff/--t_offset do not apply to kitti: KITTI poses are paired by index");
  }
  if (!(o.t_max_diff >= 0.0) || !std::isfinite(o.t_max_diff)) {
    core::ThrowInvalidArgument("--t_max_diff must be a non-negative number of seconds");
  }
  if (!std::isfinite(o.t_offset)) core::ThrowInvalidArgument("--t_offset must be finite");
  EvalOptions e;
  e.metric = metric;
  e.relation = ParsePoseRelation(o.pose_relation);
  e.association.by_index = o.format == "kitti";
  e.association.max_diff_s = o.t_max_diff;
  e.association.offset_s = o.t_offset;
  e.alignment.n_to_align = o.n_to_align;
  if (o.align && o.correct_scale) {
    e.alignment.mode = AlignmentMode::kSim3;
  } else if (o.align) {
    e.alignment.mode = AlignmentMode::kSE3;
  } else if (o.correct_scale) {
    e.alignment.mode = AlignmentMode::kScaleOnly;
  } else if (o.align_origin) {
    e.alignment.mode = AlignmentMode::kOrigin;
  }
  if (metric == Metric::kRpe) {
    e.rpe.delta = o.delta;
    e.rpe.unit = ParseDeltaUnit(o.delta_unit);
    e.rpe.rel_delta_tol = o.delta_tol;
    e.rpe.all_pairs = o.all_pairs;
    e.rpe.pairs_from_reference = o.pairs_from_reference;
    if (!(o.delta > 0.0) || !std::isfinite(o.delta)) {
      core::ThrowInvalidArgument("-d/--delta must be a positive number");
    }
    if (e.rpe.unit == DeltaUnit::kFrames && o.delta != std::floor(o.delta)) {
      core::ThrowInvalidArgument("-d/--delta must be an integer with -u f (frames)");
    }
  }
  return e;
}

std::pair<io::TrajectoryTable, io::TrajectoryTable> LoadEvoInputs(const EvoCliOptions& o,
                                                                  const core::LoggerPtr& logger) {
  io::TrajectoryTable ref = LoadEvoReference(o, logger);
  return {std::move(ref), LoadEvoEstimate(o, logger)};
}

io::TrajectoryTable LoadEvoReference(const EvoCliOptions& o, const core::LoggerPtr& logger) {
  if (o.format == "kitti") return io::ReadKitti(o.ref_path, o.ref_times, logger);
  if (!o.ref_times.empty() || !o.est_times.empty()) {
    core::ThrowInvalidArgument("--ref_times/--est_times apply to kitti only");
  }
  return o.format == "euroc" ? io::ReadEuroc(o.ref_path, logger) : io::ReadTum(o.ref_path, logger);
}

io::TrajectoryTable LoadEvoEstimate(const EvoCliOptions& o, const core::LoggerPtr& logger) {
  if (o.format == "kitti") return io::ReadKitti(o.est_path, o.est_times, logger);
  if (!o.ref_times.empty() || !o.est_times.empty()) {
    core::ThrowInvalidArgument("--ref_times/--est_times apply to kitti only");
  }
  return io::ReadTum(o.est_path, logger);
}

}  // namespace fieldslam::eval
