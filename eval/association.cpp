#include "eval/association.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/error.hpp"
#include "core/memory.hpp"

namespace fieldslam::eval {

namespace {

std::string Range(const std::vector<double>& s) {
  if (s.empty()) return "[empty]";
  const auto [lo, hi] = std::minmax_element(s.begin(), s.end());
  char buf[96];
  std::snprintf(buf, sizeof(buf), "[%.6f, %.6f] s", *lo, *hi);
  return buf;
}

}  // namespace

/// Of the sorted values around the insertion point k of s, the index closer to s (the lower
/// one on equal distances, as np.argmin).
static std::size_t CloserOfNeighbours(const std::vector<double>& sorted, std::size_t k, double s) {
  if (k == sorted.size()) return k - 1;
  if (k == 0) return 0;
  return (std::abs(sorted[k - 1] - s) <= std::abs(sorted[k] - s)) ? k - 1 : k;
}

void MatchingTimeIndices(const std::vector<double>& stamps_1, const std::vector<double>& stamps_2,
                         double max_diff, double offset_2, std::vector<std::size_t>& ids_1,
                         std::vector<std::size_t>& ids_2) {
  ids_1.clear();
  ids_2.clear();
  if (stamps_2.empty()) return;
  // evo adds the offset to a copy of stamps_2 first, then compares |s2' - s1|.
  std::vector<double> shifted;
  core::ReserveLarge(shifted, stamps_2.size());
  shifted.resize(stamps_2.size());
  for (std::size_t j = 0; j < stamps_2.size(); ++j) shifted[j] = stamps_2[j] + offset_2;
  const bool sorted = std::is_sorted(shifted.begin(), shifted.end());
  const bool queries_sorted = std::is_sorted(stamps_1.begin(), stamps_1.end());
  std::size_t cursor = 0;  // lower bound of the previous query (queries ascending)
  for (std::size_t i = 0; i < stamps_1.size(); ++i) {
    const double s1 = stamps_1[i];
    std::size_t best = 0;
    if (sorted && queries_sorted) {
      // Same answer as the binary search below, found by walking forward: O(n + m).
      while (cursor < shifted.size() && shifted[cursor] < s1) ++cursor;
      best = CloserOfNeighbours(shifted, cursor, s1);
      while (best > 0 && shifted[best - 1] == shifted[best]) --best;
    } else if (sorted) {
      // |x - s1| is unimodal over sorted x (rounding is monotone); np.argmin takes the first
      // index of the minimum, so on equal values or equal distances the lower index wins.
      const auto it = std::lower_bound(shifted.begin(), shifted.end(), s1);
      best = CloserOfNeighbours(shifted, static_cast<std::size_t>(it - shifted.begin()), s1);
      const double value = shifted[best];
      best = static_cast<std::size_t>(std::lower_bound(shifted.begin(), shifted.end(), value) -
                                      shifted.begin());
    } else {
      double best_diff = std::abs(shifted[0] - s1);
      for (std::size_t j = 1; j < shifted.size(); ++j) {
        const double d = std::abs(shifted[j] - s1);
        if (d < best_diff) {
          best_diff = d;
          best = j;
        }
      }
    }
    if (std::abs(shifted[best] - s1) <= max_diff) {
      ids_1.push_back(i);
      ids_2.push_back(best);
    }
  }
}

Association AssociateByTime(const std::vector<double>& ref_stamps_s,
                            const std::vector<double>& est_stamps_s,
                            const AssociationOptions& options) {
  if (!(options.max_diff_s >= 0.0) || !std::isfinite(options.max_diff_s)) {
    core::ThrowInvalidArgument("t_max_diff must be a finite non-negative number of seconds");
  }
  if (!std::isfinite(options.offset_s)) core::ThrowInvalidArgument("t_offset must be finite");
  if (ref_stamps_s.empty() || est_stamps_s.empty()) {
    core::ThrowInvalidArgument("cannot associate an empty trajectory");
  }
  Association a;
  a.max_diff_s = options.max_diff_s;
  a.offset_s = options.offset_s;
  const bool est_longer = est_stamps_s.size() > ref_stamps_s.size();
  if (est_longer) {
    a.max_pairs = ref_stamps_s.size();
    MatchingTimeIndices(ref_stamps_s, est_stamps_s, options.max_diff_s, options.offset_s, a.ref_ids,
                        a.est_ids);
  } else {
    a.max_pairs = est_stamps_s.size();
    MatchingTimeIndices(est_stamps_s, ref_stamps_s, options.max_diff_s, -options.offset_s,
                        a.est_ids, a.ref_ids);
  }
  if (a.ref_ids.empty()) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "with max. time diff %g s and time offset %g s",
                  options.max_diff_s, options.offset_s);
    throw core::Error(core::ErrorKind::kInput, {},
                      "found no matching timestamps between the reference " + Range(ref_stamps_s) +
                          " and the estimate " + Range(est_stamps_s) + " " + buf);
  }
  std::vector<char> seen(ref_stamps_s.size(), 0);
  for (std::size_t id : a.ref_ids) {
    a.unique_ref += seen[id] ? 0 : 1;
    seen[id] = 1;
  }
  return a;
}

Association AssociateByIndex(std::size_t ref_size, std::size_t est_size) {
  if (ref_size != est_size) {
    throw core::Error(core::ErrorKind::kInput, {},
                      "index association needs equal lengths: the reference has " +
                          std::to_string(ref_size) + " poses, the estimate " +
                          std::to_string(est_size));
  }
  if (ref_size == 0) core::ThrowInvalidArgument("cannot associate empty trajectories");
  Association a;
  a.by_index = true;
  a.max_pairs = ref_size;
  core::ReserveLarge(a.ref_ids, ref_size);
  a.ref_ids.resize(ref_size);
  for (std::size_t i = 0; i < ref_size; ++i) a.ref_ids[i] = i;
  a.est_ids = a.ref_ids;
  a.unique_ref = ref_size;
  return a;
}

}  // namespace fieldslam::eval
