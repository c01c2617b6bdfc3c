#pragma once
/// FitMonitor: what a good registration of this sensor in this place looks like, so that a
/// scan whose fit falls well below it is caught even when its inlier ratio alone passes
/// (a wrong local minimum in structured surroundings still matches many points).

#include <algorithm>
#include <array>
#include <cstddef>

#include "frontends/lidar/registration.hpp"

namespace fieldslam::frontends::lidar {

/// Running reference of the inlier ratio of the last good scans.
class FitMonitor {
 public:
  /// `max_drop`: a fit more than this below the reference is suspect (inlier ratio, 1).
  explicit FitMonitor(double max_drop) : max_drop_(max_drop) {}

  /// True when there is a reference and `fit` lies more than max_drop below it.
  bool Dropped(const FitQuality& fit) const {
    return count_ >= kMinScans && fit.inlier_ratio < Reference() - max_drop_;
  }
  /// Adds the fit of a scan that was accepted as good.
  void Add(const FitQuality& fit) {
    recent_[next_] = fit.inlier_ratio;
    next_ = (next_ + 1) % recent_.size();
    count_ = std::min(count_ + 1, recent_.size());
  }
  /// The median inlier ratio of the recent good scans (0 before any).
  double Reference() const {
    if (count_ == 0) return 0.0;
    std::array<double, kScans> sorted = recent_;
    std::sort(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(count_));
    return sorted[count_ / 2];
  }
  /// Forgets the reference.
  void Clear() { count_ = next_ = 0; }

 private:
  static constexpr std::size_t kScans = 9;     // a second at 10 Hz
  static constexpr std::size_t kMinScans = 3;  // fewer is no reference
  double max_drop_;
  std::array<double, kScans> recent_{};
  std::size_t next_ = 0;
  std::size_t count_ = 0;
};

}  // namespace fieldslam::frontends::lidar
