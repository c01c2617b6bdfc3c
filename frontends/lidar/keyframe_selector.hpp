#pragma once
/// KeyframeSelector: a scan becomes a keyframe when it has moved or turned enough since the
/// last keyframe, or too much time has passed.

#include "core/config.hpp"
#include "core/se3.hpp"
#include "core/time.hpp"
#include "core/units.hpp"

namespace fieldslam::frontends::lidar {

/// Thresholds of KeyframeSelector.
struct KeyframeOptions {
  double distance_m = 1.0;      ///< Translation since the last keyframe that makes a keyframe, m.
  double angle_deg = 10.0;      ///< Rotation since the last keyframe that makes a keyframe, deg.
  double max_interval_s = 0.0;  ///< Time since the last keyframe that makes one; 0 = never, s.

  void Visit(core::ConfigVisitor& v) {
    v.Field("distance_m", distance_m,
            core::Spec("m", "translation since the last keyframe that makes a new one").Min(0.0));
    v.Field("angle_deg", angle_deg,
            core::Spec("deg", "rotation since the last keyframe that makes a new one")
                .Range(0.0, 180.0));
    v.Field(
        "max_interval_s", max_interval_s,
        core::Spec("s", "time since the last keyframe that makes a new one; 0 = never").Min(0.0));
  }
};

/// Decides keyframes from the motion since the last one.
class KeyframeSelector {
 public:
  explicit KeyframeSelector(const KeyframeOptions& options) : options_(options) {}

  /// True when a scan at T_keyframe_scan, dt_ns after the last keyframe, is a new keyframe.
  bool IsKeyframe(const core::SE3& T_keyframe_scan, std::int64_t dt_ns) const {
    const double angle_deg = core::RadToDeg(core::AngleOf(T_keyframe_scan.rotation));
    return T_keyframe_scan.translation.norm() >= options_.distance_m ||
           angle_deg >= options_.angle_deg ||
           (options_.max_interval_s > 0.0 && core::ToSeconds(dt_ns) >= options_.max_interval_s);
  }

 private:
  KeyframeOptions options_;
};

}  // namespace fieldslam::frontends::lidar
