#pragma once
/// The estimator's keyframe policy (backends/estimator.cpp) as pure functions of the options,
/// the newest keyframe and the predicted pose: whether a frontend's keyframe proposal becomes a
/// keyframe, and after how long one is forced (test/backends/keyframe_policy_test.cpp).

#include <functional>
#include <optional>

#include "backends/backend_options.hpp"
#include "core/se3.hpp"
#include "core/state.hpp"
#include "core/time.hpp"
#include "core/units.hpp"

namespace fieldslam::backends {

/// Whether a proposal at `stamp` after the newest keyframe `last` becomes a keyframe: refused
/// closer than keyframe_min_interval_s, accepted from keyframe_max_interval_s on, and in between
/// accepted when the body pose `predict`ed at `stamp` moved at least keyframe_min_translation_m
/// or turned at least keyframe_min_rotation_deg from `last` (accepted when there is no
/// prediction). `predict` is called only in between.
inline bool AcceptKeyframeProposal(
    const EstimatorOptions& o, const core::NavState& last, core::Timestamp stamp,
    const std::function<std::optional<core::SE3>(core::Timestamp)>& predict) {
  const core::Timestamp dt = stamp - last.stamp_ns;
  if (dt < core::FromSeconds(o.keyframe_min_interval_s)) return false;
  if (dt >= core::FromSeconds(o.keyframe_max_interval_s)) return true;
  const std::optional<core::SE3> predicted = predict(stamp);
  if (!predicted) return true;
  return (predicted->translation - last.T_world_body.translation).norm() >=
             o.keyframe_min_translation_m ||
         predicted->rotation.angularDistance(last.T_world_body.rotation) >=
             core::DegToRad(o.keyframe_min_rotation_deg);
}

/// With a motion model (IMU) a keyframe is forced when none came for this long, s:
/// keyframe_max_interval_s, twice that when a frame-reporting frontend runs (LiDAR, visual,
/// odometry: its next frame is the better keyframe).
inline double ForcedKeyframeAfterS(const EstimatorOptions& o, bool frame_reporting_frontend) {
  return o.keyframe_max_interval_s * (frame_reporting_frontend ? 2.0 : 1.0);
}

}  // namespace fieldslam::backends
