// The estimator's publication, the end of the stream and outputs (backends/estimator.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <string>

#include "backends/constraint_makers.hpp"
#include "backends/estimator.hpp"
#include "backends/factor_builder.hpp"
#include "core/units.hpp"

namespace fieldslam::backends {

void Estimator::Publish(bool all_final) {
  std::vector<core::KeyframePose> batch;
  const auto consider = [&](std::int64_t id, bool final) {
    if (auto p = graph_.Publication(id, final, !final)) batch.push_back(*p);
  };
  if (all_final) {
    for (const auto& [stamp, id] : graph_.IdsByStamp()) consider(id, true);
  } else {
    for (const auto& [id, s] : window_.States()) consider(id, false);
  }
  if (!batch.empty()) bus_.Publish(batch);
}

void Estimator::Finish() {
  FinishFrontends();
  if (!graph_.empty()) {
    AttachConstraints(AttachPhase::kFinal);
    if (window_options_.final_batch && graph_.size() >= 2) {
      // Constraints the frontends find from a usable batch's estimates: another batch with
      // them, while they find more (each frontend limits its own passes, e.g.
      // lidar_frontend.loop_closure.batch_passes; kMaxBatchPasses guards against one that
      // never stops).
      constexpr int kMaxBatchPasses = 101;
      const std::int64_t first = graph_.IdsByStamp().begin()->second;
      const Eigen::Quaterniond before = graph_.Keyframe(first).state.T_world_body.rotation;
      counts_.Set("batch_passes", 1.0);
      bool usable = RunBatch();
      while (usable && counts_.ValueOr("batch_passes", 0.0) < kMaxBatchPasses &&
             AfterBatchFrontends()) {
        counts_.Add("batch_passes");
        usable = RunBatch();
      }
      if (usable && gravity_aligned_) NoteBatchTilt(first, before);
    }
  }
  // The final solve's result (or the window's, without one) is what the outputs hold: the
  // online global estimates go.
  graph_.ClearGlobalEstimates();
  Publish(true);
  bus_.Close();
}

void Estimator::NoteBatchTilt(std::int64_t first, const Eigen::Quaterniond& before) {
  // Roll and pitch of the first keyframe come from gravity (the IMU's initialization, held by
  // the gauge's estimator.initial_tilt_sigma_deg). Where the other sensors do not observe a
  // horizontal direction (a LiDAR along a canal's axis), a tilt of the whole trajectory there
  // is taken up as acceleration along it, and the batch can trade the still start's attitude
  // for whatever pulls along that direction: a tilt far beyond the prior says so.
  const Eigen::Vector3d up_before = before.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_after =
      graph_.Keyframe(first).state.T_world_body.rotation.conjugate() * Eigen::Vector3d::UnitZ();
  const double tilt_deg =
      core::RadToDeg(std::atan2(up_before.cross(up_after).norm(), up_before.dot(up_after)));
  counts_.Set("batch_first_keyframe_tilt_change_deg", tilt_deg);
  constexpr double kSigmas = 3.0;
  if (tilt_deg <= kSigmas * options_.initial_tilt_sigma_deg) return;
  char text[64];
  std::snprintf(text, sizeof(text), "%.1f deg (estimator.initial_tilt_sigma_deg %.1f)", tilt_deg,
                options_.initial_tilt_sigma_deg);
  logger_->Warn(std::string("backend: the final batch tilted the first keyframe by ") + text +
                " from the window's estimate: gravity traded for acceleration along a direction "
                "the other sensors do not observe; the trajectory may be stretched or shrunk "
                "along it (docs/BACKEND.md)");
}

std::vector<KeyframeRecord> Estimator::Keyframes() const {
  std::vector<KeyframeRecord> out;
  out.reserve(graph_.size());
  for (const auto& [stamp, id] : graph_.IdsByStamp()) out.push_back(graph_.Keyframe(id));
  return out;
}

core::Trajectory Estimator::Trajectory() const {
  core::Trajectory out;
  const auto& frames = graph_.Frames();
  if (!frames.empty()) {
    // Every reported frame is written, also those before the first keyframe: they are placed
    // from the first keyframe with the frontend's own odometry, which ran without the
    // estimator's prediction (an IMU still initializing). Diagnostics() counts them
    // ("frames_before_first_keyframe") so an evaluation can tell the start-up apart.
    for (const auto& [stamp, T] : frames) {
      if (const auto pose = FramePose(stamp)) out.push_back({stamp, *pose});
    }
    return out;
  }
  for (const auto& [stamp, id] : graph_.IdsByStamp())
    out.push_back({stamp, graph_.Keyframe(id).state.T_world_body});
  return out;
}

core::ModuleCounters Estimator::Diagnostics() const {
  core::ModuleCounters out;
  out["backend"] = counts_;
  out["backend"].Set("keyframes", static_cast<double>(graph_.size()));
  out["backend"].Set("marginalized", window_.num_marginalized());
  if (!graph_.empty()) {
    const core::Timestamp first = graph_.IdsByStamp().begin()->first;
    const auto& frames = graph_.Frames();
    out["backend"].Set(
        "frames_before_first_keyframe",
        static_cast<double>(std::distance(frames.begin(), frames.lower_bound(first))));
  }
  if (data_router_.active()) {
    out["backend"].Set("keyframe_data_delivered", static_cast<double>(data_router_.delivered()));
    out["backend"].Set("frame_data_not_keyframes", static_cast<double>(data_router_.dropped()));
  }
  for (const auto& f : frontends_) out[f->name()] = f->Diagnostics();
  return out;
}

}  // namespace fieldslam::backends
