#pragma once
/// Pairing the poses of a reference and an estimate: by time stamp as evo does it, or by index.
///
/// evo (evo/core/sync.py, matching_time_indices + associate_trajectories, v1.36): the shorter
/// trajectory is walked in order; each of its stamps takes the nearest stamp of the longer one
/// (first index on ties, no interpolation) and keeps the pair when |t_long + offset' - t_short|
/// <= max_diff. The offset is added to the estimate's stamps (offset' = +offset when the
/// estimate is the longer one, -offset applied to the reference otherwise; "longer" is strict,
/// equal lengths count the reference as the longer). The pairing is not one-to-one: two poses
/// of the shorter trajectory may take the same pose of the longer one.

#include <cstddef>
#include <vector>

namespace fieldslam::eval {

/// How two trajectories are paired.
struct AssociationOptions {
  bool by_index = false;     ///< Pair pose i with pose i (KITTI); lengths must match.
  double max_diff_s = 0.01;  ///< Largest accepted |t_ref - (t_est + offset)|, s (evo --t_max_diff).
  double offset_s = 0.0;     ///< Added to the estimate's stamps, s (evo --t_offset).
};

/// The pairs found: ref_ids[k] goes with est_ids[k], in the order of the shorter trajectory.
struct Association {
  std::vector<std::size_t> ref_ids;  ///< Index into the reference, per pair.
  std::vector<std::size_t> est_ids;  ///< Index into the estimate, per pair.
  std::size_t max_pairs = 0;         ///< Poses of the shorter trajectory (upper bound of pairs).
  bool by_index = false;             ///< True when paired by index.
  double max_diff_s = 0.0;           ///< The max_diff used, s.
  double offset_s = 0.0;             ///< The offset used, s.
  std::size_t unique_ref = 0;        ///< Distinct reference poses used (diagnostic).
  /// Number of pairs.
  std::size_t size() const { return ref_ids.size(); }
};

/// Indices into `stamps_2` of the nearest stamp (+ offset_2) to each of `stamps_1`, for those
/// within max_diff; `ids_1` receives the kept indices of stamps_1. Exactly evo's
/// matching_time_indices, in O(n log m) when stamps_2 is sorted (O(n m) otherwise).
void MatchingTimeIndices(const std::vector<double>& stamps_1, const std::vector<double>& stamps_2,
                         double max_diff, double offset_2, std::vector<std::size_t>& ids_1,
                         std::vector<std::size_t>& ids_2);

/// Pairs by time stamp (evo associate_trajectories). Throws core::Error kInput when no pair is
/// found (naming both time ranges) and kInvalidArgument for a negative max_diff or a
/// non-finite offset.
Association AssociateByTime(const std::vector<double>& ref_stamps_s,
                            const std::vector<double>& est_stamps_s,
                            const AssociationOptions& options);

/// Pairs pose i with pose i. Throws core::Error kInput when the counts differ.
Association AssociateByIndex(std::size_t ref_size, std::size_t est_size);

}  // namespace fieldslam::eval
