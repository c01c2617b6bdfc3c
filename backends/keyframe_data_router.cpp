#include "backends/keyframe_data_router.hpp"

#include <iterator>
#include <utility>

namespace fieldslam::backends {

void KeyframeDataRouter::Attach(core::KeyframeData data,
                                const std::map<core::Timestamp, std::int64_t>& id_of_stamp,
                                bool gravity_aligned) {
  if (sink_ == nullptr) return;
  if (const auto it = id_of_stamp.find(data.stamp_ns); it != id_of_stamp.end()) {
    Deliver(std::move(data), it->second, gravity_aligned);
    return;
  }
  if (!id_of_stamp.empty() && data.stamp_ns < id_of_stamp.rbegin()->first) {
    ++dropped_;  // a frame between keyframes: it never becomes one
    return;
  }
  const core::Timestamp stamp = data.stamp_ns;
  pending_[stamp] = std::move(data);
}

void KeyframeDataRouter::OnKeyframe(core::Timestamp stamp, std::int64_t id, bool gravity_aligned) {
  const auto end = pending_.upper_bound(stamp);
  for (auto it = pending_.begin(); it != end; ++it) {
    if (it->first == stamp) {
      Deliver(std::move(it->second), id, gravity_aligned);
    } else {
      ++dropped_;
    }
  }
  pending_.erase(pending_.begin(), end);
}

void KeyframeDataRouter::Deliver(core::KeyframeData data, std::int64_t id, bool gravity_aligned) {
  data.keyframe_id = id;
  data.gravity_aligned = gravity_aligned;
  if (pose_of_) data.T_world_body_at_handover = pose_of_(id);
  sink_->Accept(std::move(data));
  ++delivered_;
}

}  // namespace fieldslam::backends
