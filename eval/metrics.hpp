#pragma once
/// Pose errors and their statistics, as evo/core/metrics.py and evo/core/filters.py define
/// them (v1.36).
///
/// Poses are 3x4 [R | t]; inverses use R^T (lie_algebra.se3_inverse), never re-orthonormalize.
///   APE   E_i = P_est,i^-1 Q_ref,i (Kuemmerle et al. 2009). trans_part: |t_est - t_ref| (m);
///         rot_part: |R(E) - I|_F; full: |E - I_4|_F; angle: angle of R(E) (deg or rad).
///   RPE   E_ij = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j) (Sturm et al. 2012) with the same reductions;
///         point_distance: | |q_i - q_j| - |p_i - p_j| |.
///   Angles are |rotvec| of the quaternion of R computed as scipy's Rotation.from_matrix does.
/// Pairs (i, j) for RPE from the poses of the estimate (or the reference):
///   frames  consecutive: ids 0, d, 2d, ...; all pairs: (i, i + d).
///   meters  consecutive: ids where the path accumulated since the last id reaches d (the first
///           id is the first pose where it reaches d); all pairs: for each i the j > i whose
///           path distance from i is nearest to d, kept within d * rel_tol.
///   degrees/radians consecutive: the relative angle between neighbours accumulated from the
///           current start until it reaches d; all pairs: every j > i whose direct relative
///           angle to i is within d +- d * rel_tol (O(n^2)).
/// Statistics: rmse, mean, median (mean of the middle two for even n), std (population),
/// min, max, sse (sum of squares), count.

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "io/trajectory_io.hpp"

namespace fieldslam::eval {

using io::Pose34;

/// What part of a pose error is measured (evo -r).
enum class PoseRelation {
  kTranslation,    ///< trans_part, m.
  kRotationPart,   ///< rot_part, |R - I|_F, unitless.
  kFull,           ///< full, |E - I|_F, unitless.
  kAngleDeg,       ///< angle_deg, deg.
  kAngleRad,       ///< angle_rad, rad.
  kPointDistance,  ///< point_distance, m.
};

/// evo's option name of a relation ("trans_part", ...).
const char* OptionName(PoseRelation relation);
/// evo's title text of a relation ("translation part", "rotation angle", ...).
const char* Description(PoseRelation relation);
/// Unit of the errors ("m", "deg", "rad", "" for unitless).
const char* UnitOf(PoseRelation relation);
/// The relation of an evo option name; throws kInvalidArgument for unknown names.
PoseRelation ParsePoseRelation(const std::string& name);

/// Unit of the RPE delta (evo -u).
enum class DeltaUnit { kFrames, kMeters, kDegrees, kRadians };
/// evo's letter of a unit ("f", "m", "d", "r").
const char* OptionName(DeltaUnit unit);
/// Long name ("frames", "m", "deg", "rad").
const char* Description(DeltaUnit unit);
/// The unit of an evo letter; throws kInvalidArgument otherwise.
DeltaUnit ParseDeltaUnit(const std::string& name);

/// Summary statistics of an error series (evo's stats keys plus the count).
struct Statistics {
  double rmse = 0.0;      ///< sqrt(mean(e^2)).
  double mean = 0.0;      ///< Arithmetic mean.
  double median = 0.0;    ///< Median.
  double std = 0.0;       ///< Population standard deviation.
  double min = 0.0;       ///< Smallest error.
  double max = 0.0;       ///< Largest error.
  double sse = 0.0;       ///< Sum of squared errors.
  std::size_t count = 0;  ///< Number of errors.
};

/// Statistics of `errors`; throws kNumerical when empty or when a value is not finite.
Statistics ComputeStatistics(const std::vector<double>& errors);

/// Rotation angle (rad, in [0, pi]) of a 3x3 matrix the way scipy's Rotation.from_matrix +
/// as_rotvec computes it (Shepperd-style quaternion, normalized, 2 atan2(|v|, |w|)).
double RotationAngle(const Eigen::Matrix3d& R);

/// [R | t]^-1 = [R^T | -R^T t] (evo se3_inverse).
Pose34 InverseSE3(const Pose34& p);
/// a * b for 3x4 poses.
Pose34 Compose(const Pose34& a, const Pose34& b);
/// a^-1 * b (evo relative_se3).
Pose34 Relative(const Pose34& a, const Pose34& b);

/// The error value of one pose-error matrix E for a relation (not kTranslation/kPointDistance
/// special cases: those use the translation of E).
double ReduceError(const Pose34& E, PoseRelation relation);

/// APE per associated pose (ref and est of equal length).
std::vector<double> ApeErrors(const std::vector<Pose34>& ref, const std::vector<Pose34>& est,
                              PoseRelation relation);

/// An RPE pose pair (i, j), i < j.
using IdPair = std::pair<std::size_t, std::size_t>;

/// Pair selection of the RPE.
struct RpeOptions {
  double delta = 1.0;                   ///< Pair distance, in `unit` (evo -d).
  DeltaUnit unit = DeltaUnit::kFrames;  ///< Unit of delta (evo -u).
  double rel_delta_tol = 0.1;         ///< Relative tolerance for all-pairs modes (evo --delta_tol).
  bool all_pairs = false;             ///< Every pair instead of consecutive ones (--all_pairs).
  bool pairs_from_reference = false;  ///< Select pairs on the reference (--pairs_from_reference).
};

/// The pairs of `poses` at distance delta. Throws kInvalidArgument for an invalid delta and
/// kInput when no pair results (naming delta and the trajectory length).
std::vector<IdPair> RpePairs(const std::vector<Pose34>& poses, const RpeOptions& options);

/// RPE per pair.
std::vector<double> RpeErrors(const std::vector<Pose34>& ref, const std::vector<Pose34>& est,
                              const std::vector<IdPair>& pairs, PoseRelation relation);

/// Accumulated path length at each pose, m (evo geometry.accumulated_distances).
std::vector<double> AccumulatedDistances(const std::vector<Pose34>& poses);

}  // namespace fieldslam::eval
