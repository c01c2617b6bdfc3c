#pragma once
/// One evaluation of an estimate against a reference: associate, align, measure, summarize.
/// The same steps in the same order as evo's main_ape.ape / main_rpe.rpe (associate by time
/// unless by index; Umeyama (-a/-s) then origin alignment; then the metric). Inputs are never
/// modified; the result carries the association, the alignment and its diagnostics.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/logger.hpp"
#include "eval/alignment.hpp"
#include "eval/association.hpp"
#include "eval/metrics.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::eval {

/// Absolute or relative pose error.
enum class Metric { kApe, kRpe };
/// "ape" or "rpe".
const char* ToString(Metric metric);

/// Everything one evaluation needs besides the two trajectories.
struct EvalOptions {
  Metric metric = Metric::kApe;                        ///< APE or RPE.
  PoseRelation relation = PoseRelation::kTranslation;  ///< evo -r.
  AssociationOptions association;                      ///< Time or index pairing.
  AlignmentOptions alignment;  ///< evo -a / -s / --align_origin / --n_to_align.
  RpeOptions rpe;              ///< RPE pairs (ignored for APE).
  bool keep_positions = true;  ///< Fill EvalResult's position lists (plots, per-axis RMSE).
};

/// The outcome of one evaluation.
struct EvalResult {
  EvalOptions options;         ///< What was asked.
  std::string ref_name;        ///< Reference source.
  std::string est_name;        ///< Estimate source.
  std::string title;           ///< evo-style title ("APE w.r.t. translation part (m)\n(...)").
  std::string unit;            ///< Unit of the errors ("m", "deg", "" for unitless).
  Association association;     ///< The pose pairs used.
  Alignment alignment;         ///< The alignment applied to the estimate.
  std::vector<double> errors;  ///< One value per pose (APE) or pair (RPE).
  Statistics stats;            ///< Summary of `errors`.
  std::vector<IdPair> pairs;   ///< RPE pairs in associated indices (empty for APE).
  std::vector<double> error_times_s;      ///< Seconds from the first associated estimate stamp of
                                          ///< each error (APE: pose; RPE: pair end), or empty.
  std::vector<double> error_distances_m;  ///< Reference path length at each error, m.
  std::vector<Eigen::Vector3d> ref_positions;  ///< Associated reference positions, m.
  std::vector<Eigen::Vector3d> est_positions;  ///< Associated, aligned estimate positions, m.
  std::vector<double> ref_accuracy_m;          ///< Associated reference accuracy, m (or empty).
  double ref_path_length_m = 0.0;              ///< Path length of the associated reference, m.
  std::vector<std::string> warnings;           ///< Things the user should know (also logged).
};

/// Runs one evaluation. Throws core::Error: kInput (no overlap, length mismatch, no RPE pair),
/// kNumerical (degenerate alignment), kInvalidArgument (inconsistent options).
EvalResult Evaluate(const io::TrajectoryTable& ref, const io::TrajectoryTable& est,
                    const EvalOptions& options, const core::LoggerPtr& logger = core::NullLogger());

/// Associates and aligns only: the associated reference poses and the aligned estimate.
struct AlignedPair {
  Association association;  ///< Pairs used.
  Alignment alignment;      ///< Alignment applied.
  /// Associated reference poses. When the association is the identity this points into the
  /// input table without copying (the table must outlive the AlignedPair).
  std::shared_ptr<const std::vector<Pose34>> ref;
  std::vector<Pose34> est;           ///< Associated estimate poses, aligned.
  std::vector<double> est_stamps_s;  ///< Associated estimate stamps, s (or empty).
};
/// The first two steps of Evaluate.
AlignedPair AssociateAndAlign(const io::TrajectoryTable& ref, const io::TrajectoryTable& est,
                              const EvalOptions& options);

}  // namespace fieldslam::eval
