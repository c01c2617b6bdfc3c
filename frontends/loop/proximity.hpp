#pragma once
/// Loop candidates by proximity: the search that trusts the estimate. Among stored keyframes,
/// the one whose current estimated position is nearest the new keyframe's, within a radius; a
/// closure is only looked for there. It finds revisits while the drift stays below the radius;
/// beyond it, place recognition (scan_context.hpp, visual_place_database.hpp) does.
///
/// Header-only: the stored keyframes are any map by stamp (the LiDAR loop closer's submaps), and
/// the estimates come from a callable, so the search always uses the newest ones.

#include <Eigen/Core>
#include <map>
#include <optional>
#include <utility>

#include "core/se3.hpp"
#include "core/time.hpp"

namespace fieldslam::frontends::loop {

/// The stored keyframe (stamp at most `newest`) nearest `p_world` within `radius_m`, with its
/// estimated pose; nullopt when none (or radius_m <= 0: the search is off). `pose_of(stamp)`
/// returns an optional core::SE3; keyframes without a finite estimate are skipped. Ties go to
/// the newer keyframe.
template <class Stored, class PoseOf>
std::optional<std::pair<core::Timestamp, core::SE3>> NearestWithin(
    const std::map<core::Timestamp, Stored>& stored, core::Timestamp newest,
    const Eigen::Vector3d& p_world, double radius_m, const PoseOf& pose_of) {
  std::optional<std::pair<core::Timestamp, core::SE3>> best;
  if (radius_m <= 0.0) return best;
  double best_d2 = radius_m * radius_m;
  for (auto it = stored.begin(); it != stored.end() && it->first <= newest; ++it) {
    const std::optional<core::SE3> T = pose_of(it->first);
    if (!T || !T->translation.allFinite() || !T->rotation.coeffs().allFinite()) continue;
    const double d2 = (T->translation - p_world).squaredNorm();
    if (d2 <= best_d2) {
      best_d2 = d2;
      best = std::make_pair(it->first, *T);
    }
  }
  return best;
}

}  // namespace fieldslam::frontends::loop
