#pragma once
/// The ENU origin of the geo-frame chosen from a consistent set of early fixes, not from the
/// first one: a first fix 1 km off would otherwise become the origin, and the good fixes after
/// it would fail the jump test against it.
///
/// Fixes are held in a provisional tangent frame at the first held fix. Two fixes agree when
/// their distance is within max_speed_mps times their time apart plus 3 sigma of both; once one
/// held fix agrees with at least min_fixes - 1 others, the earliest fix of that set is the
/// origin. The set's fixes go on in time order; the others are rejected.

#include <optional>
#include <vector>

#include "core/geodesy.hpp"
#include "core/measurements.hpp"

namespace fieldslam::frontends::gnss {

/// Holds early WGS84 fixes until min_fixes of them agree, then names the origin.
class OriginSelector {
 public:
  /// `min_fixes` agreeing fixes choose the origin; `max_speed_mps` bounds how far they may move.
  OriginSelector(int min_fixes, double max_speed_mps);

  /// What Add decided once the origin is chosen (empty before).
  struct Choice {
    core::Geodetic origin;                  ///< The earliest fix of the agreeing set.
    std::vector<core::GnssFix> consistent;  ///< The agreeing set, in time order.
    std::vector<core::GnssFix> rejected;    ///< The held fixes that disagree with it.
  };

  /// Holds `fix` (sigma: its horizontal-and-vertical 1-sigma, m); returns the choice once made.
  /// Beyond 4 * min_fixes held fixes the oldest is dropped into `dropped`.
  std::optional<Choice> Add(const core::GnssFix& fix, double sigma_m,
                            std::vector<core::GnssFix>* dropped);

 private:
  struct Held {
    core::GnssFix fix;
    Eigen::Vector3d p;  // in the provisional frame, m
    double sigma_m;
  };
  bool Agree(const Held& a, const Held& b) const;

  int min_fixes_;
  double max_speed_mps_;
  std::optional<core::LocalEnuFrame> provisional_;
  std::vector<Held> held_;
};

}  // namespace fieldslam::frontends::gnss
