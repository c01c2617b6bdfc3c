#include "frontends/visual/visual_frontend.hpp"

#include <Eigen/Cholesky>
#include <set>
#include <variant>

namespace fieldslam::frontends::visual {

VisualFrontend::VisualFrontend(const core::StereoCalibration& calibration,
                               const VisualOdometryOptions& odometry,
                               const VisualFrontendOptions& options, const core::SE3& T_body_camera,
                               core::LoggerPtr logger)
    : odometry_(calibration, odometry, std::move(logger)),
      options_(options),
      T_body_camera_(T_body_camera),
      loop_guard_(options.loop_closure.guard) {
  if (options_.loop_closure.enabled || options_.map_features) odometry_.KeepStereoFeatures(true);
  if (options_.loop_closure.enabled) {
    loop_.emplace(options_.loop_closure, odometry_.camera(),
                  T_body_camera_ * odometry_.T_left_rectified(), odometry.tracking,
                  options_.information_scale);
  }
}

void VisualFrontend::Consume(const core::Measurement& m, EstimatorContext& ctx) {
  if (const auto* fix = std::get_if<core::GnssFix>(&m)) {
    if (localizer_ && !track_.start()) track_.ConsumeFix(*fix);
    return;
  }
  const auto* frame_ptr = std::get_if<std::shared_ptr<const core::StereoFrame>>(&m);
  if (frame_ptr == nullptr || *frame_ptr == nullptr) return;
  const core::StereoFrame& frame = **frame_ptr;
  counts_.Add("frames");
  std::optional<core::SE3> prediction;
  const auto last = last_stamp_ ? frames_.find(*last_stamp_) : frames_.end();
  if (options_.use_imu_prediction && ctx.GravityAligned() && last != frames_.end()) {
    const auto a = ctx.PredictState(*last_stamp_);
    const auto b = ctx.PredictState(frame.stamp_ns);
    if (a && b) {
      const core::SE3 T_body = a->T_world_body.Inverse() * b->T_world_body;
      prediction =
          last->second.T_world_camera * (T_body_camera_.Inverse() * T_body * T_body_camera_);
    }
  }
  const VisualOdometryResult r = odometry_.Track(frame, prediction);
  counts_.Add(ToString(r.status));
  if (r.status == TrackingStatus::kSkipped) return;
  Frame f;
  f.T_world_camera = r.T_world_camera;
  if (r.status == TrackingStatus::kOk) {
    const Eigen::LDLT<core::Matrix6d> ldlt(options_.information_scale * r.information);
    if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
      f.covariance = ldlt.solve(core::Matrix6d::Identity());
      f.measured = f.covariance.allFinite();
    }
  }
  if (options_.coupling == "tight" && r.status != TrackingStatus::kLost)
    f.observations = r.observations;
  if (loop_ || options_.map_features || localizer_) f.features = std::move(r.features);
  last_stamp_ = frame.stamp_ns;
  frames_[frame.stamp_ns] = std::move(f);
  if (localizer_) FindStart(frame.stamp_ns, ctx);
  ctx.ReportFramePose(frame.stamp_ns, T_body_camera_ * r.T_world_camera * T_body_camera_.Inverse());
  if (r.status == TrackingStatus::kOk) ctx.ProposeKeyframe(frame.stamp_ns);
}

void VisualFrontend::OnKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                                EstimatorContext& ctx) {
  OnKeyframeMap(previous, stamp, ctx);
  // Localizing on a saved map, nothing is added to a map: no loop closure either.
  if (loop_ && !localizer_) CloseLoop(stamp, ctx);
  if (options_.coupling == "tight") {
    SendObservations(stamp, ctx);
    frames_.erase(frames_.begin(), frames_.lower_bound(stamp));
    return;
  }
  if (previous) RelativePose(*previous, stamp, ctx);
}

void VisualFrontend::RelativePose(core::Timestamp previous, core::Timestamp stamp,
                                  EstimatorContext& ctx) {
  const auto a = frames_.find(previous);
  const auto b = frames_.find(stamp);
  if (a == frames_.end() || b == frames_.end()) return;  // keyframe not at a stereo frame
  // Compose the frame motions of (a, b] and their covariances on the right.
  core::SE3 T_ab;
  core::Matrix6d S = core::Matrix6d::Zero();
  bool measured = true;
  for (auto it = std::next(a); it != std::next(b) && measured; ++it) {
    const auto prev = std::prev(it);
    const core::SE3 T_rel = prev->second.T_world_camera.Inverse() * it->second.T_world_camera;
    const core::Matrix6d Ad = T_rel.Inverse().Adjoint();
    S = Ad * S * Ad.transpose() + it->second.covariance;
    T_ab = T_ab * T_rel;
    measured = it->second.measured;
  }
  frames_.erase(frames_.begin(), a);
  if (!measured) {
    counts_.Add("unmeasured_keyframe_pairs");
    return;
  }
  core::RelativePoseConstraint c;
  c.from_ns = previous;
  c.to_ns = stamp;
  c.T_from_to = T_body_camera_ * T_ab * T_body_camera_.Inverse();
  c.source = "visual";
  // Camera tangent -> body tangent (Ad of T_body_camera) -> [dt in a, dphi]: diag(R_ab, I).
  const core::Matrix6d Ad_bc = T_body_camera_.Adjoint();
  core::Matrix6d B = core::Matrix6d::Identity();
  B.topLeftCorner<3, 3>() = c.T_from_to.rotation.toRotationMatrix();
  const core::Matrix6d S_factor = B * Ad_bc * S * Ad_bc.transpose() * B.transpose();
  const Eigen::LDLT<core::Matrix6d> ldlt(S_factor);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return;
  c.information = ldlt.solve(core::Matrix6d::Identity());
  c.information = 0.5 * (c.information + c.information.transpose()).eval();
  counts_.Add("constraints");
  ctx.Add(c);
}

void VisualFrontend::CloseLoop(core::Timestamp stamp, EstimatorContext& ctx) {
  // The guard's drift bound needs the path between the keyframes of a loop.
  if (const auto estimate = ctx.PredictState(stamp))
    loop_guard_.NoteKeyframe(stamp, estimate->T_world_body.translation);
  const auto frame = frames_.find(stamp);
  if (frame == frames_.end() || frame->second.features.size() == 0) return;
  const auto pose_of = [&ctx](core::Timestamp t) -> std::optional<core::SE3> {
    const auto s = ctx.PredictState(t);
    if (!s) return std::nullopt;
    return s->T_world_body;
  };
  const std::size_t forgotten = loop_->forgotten();
  const VisualLoopAttempt a = loop_->AddKeyframe(stamp, std::move(frame->second.features), pose_of);
  if (loop_->forgotten() > forgotten) {
    if (forgotten == 0)
      ctx.log().Warn("visual: loop closure keeps the features of " + std::to_string(loop_->size()) +
                     " keyframes (loop_closure.max_stored_features); older places cannot be "
                     "closed any more");
    counts_.Set("loop_place_forgotten", static_cast<double>(loop_->forgotten()));
  }
  if (a.verified == 0) return;
  counts_.Add("loop_place_verified", a.verified);
  if (!a.accepted) {
    ctx.log().Debug("visual: no loop closure of the keyframe at t=" + core::FormatSeconds(stamp) +
                    " s: " + a.reason);
    return;
  }
  // Verified, but found by appearance alone: to the graph only once consistent.
  counts_.Add("loop_place_candidates");
  for (const core::RelativePoseConstraint& c : loop_guard_.Offer(a.constraint, ctx)) {
    counts_.Add("loop_place_closures");
    ctx.log().Info("visual: loop closure of the keyframe at t=" + core::FormatSeconds(c.to_ns) +
                   " s with the one at t=" + core::FormatSeconds(c.from_ns) +
                   " s by place recognition");
    ctx.Add(c);
  }
  for (const core::LoopWithdrawal& w : loop_guard_.TakeWithdrawn()) {
    ctx.log().Info("visual: loop closure of the keyframe at t=" + core::FormatSeconds(w.to_ns) +
                   " s with the one at t=" + core::FormatSeconds(w.from_ns) +
                   " s withdrawn: no longer consistent with the other closures");
    ctx.Add(w);
  }
  counts_.Set("loop_place_implausible", static_cast<double>(loop_guard_.implausible()));
  counts_.Set("loop_place_withdrawn_later", static_cast<double>(loop_guard_.withdrawn_later()));
}

void VisualFrontend::SendObservations(core::Timestamp stamp, EstimatorContext& ctx) {
  const RectifiedCamera& cam = odometry_.camera();
  if (!camera_sent_) {
    core::StereoCameraModel model;
    model.fx = cam.fx;
    model.fy = cam.fy;
    model.cx = cam.cx;
    model.cy = cam.cy;
    model.baseline_m = cam.baseline_m;
    model.T_body_camera = T_body_camera_ * odometry_.T_left_rectified();
    model.source = name();
    ctx.Add(model);
    camera_sent_ = true;
  }
  // Landmarks the odometry culled never come back: forget their anchors.
  std::set<std::int64_t> alive;
  for (const Landmark& l : odometry_.map().landmarks()) alive.insert(l.id);
  for (auto it = anchors_.begin(); it != anchors_.end();)
    it = alive.count(it->first) ? std::next(it) : anchors_.erase(it);
  const auto frame = frames_.find(stamp);
  if (frame == frames_.end()) return;  // keyframe not at a stereo frame
  int anchored = 0;
  for (const StereoObservation& o : frame->second.observations) {
    core::StereoLandmarkObservation out;
    out.landmark_id = o.landmark_id;
    out.target_ns = stamp;
    out.measured = Eigen::Vector3d(o.pixel_left.x(), o.pixel_left.y(), o.u_right);
    out.sigma_px = o.sigma_px;
    out.source = name();
    auto a = anchors_.find(o.landmark_id);
    if (a == anchors_.end()) {
      // The first keyframe seeing it in stereo anchors it.
      if (!o.has_right() || !(o.disparity_px >= options_.min_anchor_disparity_px) ||
          anchored >= options_.max_new_landmarks_per_keyframe)
        continue;
      Anchor anchor;
      anchor.stamp = stamp;
      anchor.bearing = Eigen::Vector2d((o.pixel_left.x() - cam.cx) / cam.fx,
                                       (o.pixel_left.y() - cam.cy) / cam.fy);
      anchor.inverse_depth = o.disparity_px / (cam.fx * cam.baseline_m);
      a = anchors_.emplace(o.landmark_id, anchor).first;
      ++anchored;
    }
    out.anchor_ns = a->second.stamp;
    out.anchor_bearing = a->second.bearing;
    out.initial_inverse_depth = a->second.inverse_depth;
    ctx.Add(out);
    counts_.Add("landmark_observations");
  }
}

}  // namespace fieldslam::frontends::visual
