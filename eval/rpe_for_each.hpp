#pragma once
/// Mean RPE for each of several sub-sequence sizes ("bins"), as evo's former `evo_rpe-for-each`
/// tool computed it (evo 1.0/1.1, 2017-2018: evo/main_rpe_for_each.py with
/// evo/algorithms/{filters,metrics,sync}.py; the tool was later removed). evo's test data
/// keeps two of its results (res_files/*_rpe-for-each.zip); this module reproduces them.
///
/// For each bin b with relative tolerance r (tol = b * r):
///   1. pairs (i, j) are chosen on the *reference* poses by the mode:
///      path           for every i, the j found by evo's bounded binary search for the path
///                     length L(i, j) = sum_{k=i}^{j-1} |p_k+1 - p_k| nearest to b among the
///                     candidates with b - tol <= L <= b + tol (all pairs, at most one per i).
///                     The search runs over all indices 0..n-1 (L = 0 for j <= i): mid =
///                     (lo + hi) / 2; inside the bounds it moves left while |L(mid-1) - b| <=
///                     |L(mid) - b|, right while |L(mid+1) - b| < |L(mid) - b|, else stops;
///                     outside it halves towards b. It finds a local optimum, as evo's did.
///      angle (deg)    consecutive pairs: ids 0, then each k where the sum of |a_k - a_k-1|
///                     since the last id reaches b, with a_k the rotation angle of the
///                     *absolute* orientation R_k (arccos((tr R - 1) / 2), deg); tol unused.
///      speed (m/s)    pairs (k, k+1) with |p_k+1 - p_k| / (t_k+1 - t_k) within b +- tol.
///      angular_speed  pairs (k, k+1) with (a_k+1 - a_k) / (t_k+1 - t_k) within b +- tol
///                     (deg/s, signed, absolute angles as above).
///   2. E_ij = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j) on the associated (optionally aligned) estimate;
///      trans_part |t(E)| (m), angle_deg / angle_rad arccos((tr R(E) - 1) / 2) (old evo's
///      so3_log, not the rotvec angle of today's evo).
///   3. the bin's result is the mean of those errors (the full statistics are kept too).
/// Association of time-stamped inputs is evo 1.x's two-pass one: each stamp of the shorter
/// trajectory takes the nearest stamp of the longer (within t_max_diff), then each selected
/// stamp of the longer takes the nearest of the shorter. With no two poses competing for one
/// partner this equals today's association. (Old evo added the offset to the stamps in place,
/// so a non-zero offset counted twice in its second pass; here it counts once, in both.)
/// Without stamps (KITTI) pose i pairs with pose i.

#include <cstddef>
#include <string>
#include <vector>

#include "core/logger.hpp"
#include "eval/alignment.hpp"
#include "eval/association.hpp"
#include "eval/metrics.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::eval {

/// What a bin measures (evo_rpe-for-each -m).
enum class SubsequenceMode { kPath, kAngle, kSpeed, kAngularSpeed };
/// evo's name ("path", "angle", "speed", "angular_speed").
const char* ToString(SubsequenceMode mode);
/// Unit of a mode's bins ("m", "deg", "m/s", "deg/s").
const char* BinUnit(SubsequenceMode mode);
/// The mode of an evo name; throws kInvalidArgument otherwise.
SubsequenceMode ParseSubsequenceMode(const std::string& name);

/// Everything besides the two trajectories.
struct RpeForEachOptions {
  PoseRelation relation = PoseRelation::kTranslation;  ///< trans_part, angle_deg or angle_rad.
  SubsequenceMode mode = SubsequenceMode::kPath;       ///< How sub-sequences are measured.
  std::vector<double> bins;      ///< Sub-sequence sizes, in BinUnit(mode) (evo -b).
  std::vector<double> rel_tols;  ///< Relative tolerance per bin (evo -t), same count as bins.
  AlignmentMode alignment = AlignmentMode::kNone;  ///< kNone, kSE3, kSim3 or kScaleOnly.
  AssociationOptions association;                  ///< t_max_diff / t_offset; by_index for KITTI.
};

/// The result of one bin.
struct RpeForEachBin {
  double bin = 0.0;       ///< Sub-sequence size, BinUnit(mode).
  double tol = 0.0;       ///< Absolute tolerance used (bin * rel_tol).
  std::size_t pairs = 0;  ///< Pose pairs found.
  Statistics stats;       ///< Of the pairs' errors; stats.mean is evo's value.
};

/// The outcome: one mean per bin.
struct RpeForEachResult {
  RpeForEachOptions options;        ///< What was asked.
  std::string ref_name;             ///< Reference source.
  std::string est_name;             ///< Estimate source.
  std::string title;                ///< evo's title ("mean RPE w.r.t. translation part\n...").
  std::string unit;                 ///< Unit of the errors ("m", "deg", "rad").
  Association association;          ///< Pose pairs of reference and estimate.
  Alignment alignment;              ///< Applied to the estimate.
  std::vector<RpeForEachBin> bins;  ///< One per requested bin, in order.
  /// The means, one per bin (evo's error_array).
  std::vector<double> Means() const;
};

/// evo 1.x's association (see the header comment). Throws kInput when nothing pairs.
Association AssociateTwoPass(const std::vector<double>& ref_stamps_s,
                             const std::vector<double>& est_stamps_s,
                             const AssociationOptions& options);

/// Pairs of `poses` for one bin (`stamps_s` needed by the speed modes). May be empty.
std::vector<IdPair> SubsequencePairs(const std::vector<Pose34>& poses,
                                     const std::vector<double>& stamps_s, SubsequenceMode mode,
                                     double bin, double tol);

/// Runs all bins. Throws core::Error: kInvalidArgument (no bins, counts differ, a relation
/// other than trans_part/angle_*, speed modes without stamps), kInput (no association, a bin
/// without pairs, naming the bin), kNumerical (degenerate alignment).
RpeForEachResult EvaluateRpeForEach(const io::TrajectoryTable& ref, const io::TrajectoryTable& est,
                                    const RpeForEachOptions& options,
                                    const core::LoggerPtr& logger = core::NullLogger());

/// The console table: title, then "bin(unit)  mean" per bin with the pair count.
std::string FormatRpeForEach(const RpeForEachResult& result);
/// JSON: title, names, mode, relation, unit, bin_unit, `stats` ({"10.0": mean, ...} as evo's
/// stats.json), `error_array` (means), `bins` (bins, the x array evo stored as
/// seconds_from_start), per-bin `tol`, `pairs` and full statistics, association, alignment.
std::string RpeForEachToJson(const RpeForEachResult& result);

}  // namespace fieldslam::eval
