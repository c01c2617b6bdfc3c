#pragma once
/// Passes the frontends' frame data (core/keyframe_data.hpp) on to a sink once the frame is a
/// keyframe, with its id. Data of a frame arrives before its keyframe is made (the scan was
/// registered, then proposed) or after (a scan held for its IMU deskew); data of a frame that
/// never becomes a keyframe is dropped as soon as a later keyframe exists.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>

#include "core/keyframe_data.hpp"

namespace fieldslam::backends {

/// Frame data held until its keyframe is decided.
class KeyframeDataRouter {
 public:
  /// The sink (not owned; it outlives the estimator's use); nullptr: data is not wanted.
  void SetSink(core::KeyframeDataSink* sink) { sink_ = sink; }
  /// The estimator's current pose of a keyframe, stamped on the data it hands on.
  void SetPoseLookup(std::function<std::optional<core::SE3>(std::int64_t id)> pose_of) {
    pose_of_ = std::move(pose_of);
  }
  /// True when a sink takes data.
  bool active() const { return sink_ != nullptr; }
  /// Data of the frame at data.stamp_ns; `id_of_stamp` holds the keyframes made so far (data
  /// of a frame older than the newest of them and not among them is dropped).
  void Attach(core::KeyframeData data, const std::map<core::Timestamp, std::int64_t>& id_of_stamp,
              bool gravity_aligned);
  /// A keyframe was made: hands its data and drops that of older frames.
  void OnKeyframe(core::Timestamp stamp, std::int64_t id, bool gravity_aligned);
  /// Frames handed on / dropped as never keyframes.
  std::size_t delivered() const { return delivered_; }
  std::size_t dropped() const { return dropped_; }

 private:
  void Deliver(core::KeyframeData data, std::int64_t id, bool gravity_aligned);

  core::KeyframeDataSink* sink_ = nullptr;
  std::function<std::optional<core::SE3>(std::int64_t id)> pose_of_;
  std::map<core::Timestamp, core::KeyframeData> pending_;
  std::size_t delivered_ = 0;
  std::size_t dropped_ = 0;
};

}  // namespace fieldslam::backends
