#include "backends/graph_state.hpp"

#include <Eigen/Core>
#include <algorithm>

#include "backends/factor_builder.hpp"
#include "core/error.hpp"
#include "factors/parameter_layout.hpp"

namespace fieldslam::backends {

GraphState::Entry& GraphState::At(std::int64_t id) {
  auto it = keyframes_.find(id);
  if (it == keyframes_.end())
    core::ThrowInvalidArgument("GraphState: no keyframe " + std::to_string(id));
  return it->second;
}

const GraphState::Entry& GraphState::At(std::int64_t id) const {
  auto it = keyframes_.find(id);
  if (it == keyframes_.end())
    core::ThrowInvalidArgument("GraphState: no keyframe " + std::to_string(id));
  return it->second;
}

std::int64_t GraphState::AddKeyframe(const core::NavState& state) {
  if (!keyframes_.empty() && state.stamp_ns <= Newest().state.stamp_ns)
    core::ThrowInvalidArgument("GraphState: keyframe at t=" + core::FormatSeconds(state.stamp_ns) +
                               " s is not after the newest");
  const std::int64_t id = next_id_;
  InsertKeyframe(id, state);
  return id;
}

void GraphState::InsertKeyframe(std::int64_t id, const core::NavState& state) {
  if (!keyframes_.empty() && id <= keyframes_.rbegin()->first)
    core::ThrowInvalidArgument("GraphState: keyframe id " + std::to_string(id) +
                               " is not after the newest");
  next_id_ = id + 1;
  Entry& e = keyframes_[id];
  e.record.id = id;
  if (auto it = frames_.find(state.stamp_ns); it != frames_.end())
    e.record.T_odom_body = it->second;
  id_of_stamp_[state.stamp_ns] = id;
  SetState(id, state);
}

void GraphState::SetState(std::int64_t id, const core::NavState& state) {
  Entry& e = At(id);
  e.record.state = state;
  factors::PackPose(state.T_world_body, e.pose.data());
  factors::PackSpeedBias(state, e.speed_bias.data());
}

void GraphState::PullState(std::int64_t id) {
  Entry& e = At(id);
  core::NavState& s = e.record.state;
  s.T_world_body = factors::UnpackPose(e.pose.data());
  s.T_world_body.rotation.normalize();
  const Eigen::Map<const Eigen::Matrix<double, 9, 1>> sb(e.speed_bias.data());
  s.v_world = sb.head<3>();
  s.gyro_bias = sb.segment<3>(3);
  s.accel_bias = sb.tail<3>();
}

void GraphState::SetCovariance(std::int64_t id, const core::Matrix6d& covariance) {
  At(id).record.covariance = covariance;
}

const KeyframeRecord& GraphState::Keyframe(std::int64_t id) const { return At(id).record; }

const KeyframeRecord& GraphState::Newest() const {
  if (keyframes_.empty()) core::ThrowInvalidArgument("GraphState: no keyframes");
  return keyframes_.rbegin()->second.record;
}

std::optional<std::int64_t> GraphState::IdAt(core::Timestamp stamp) const {
  auto it = id_of_stamp_.find(stamp);
  if (it == id_of_stamp_.end()) return std::nullopt;
  return it->second;
}

void GraphState::ReportFrame(core::Timestamp stamp, const core::SE3& T_odom_body) {
  frames_[stamp] = T_odom_body;
  // A frame reported after its keyframe was made (a LiDAR scan held for its IMU deskew).
  if (const auto id = IdAt(stamp)) {
    KeyframeRecord& kf = At(*id).record;
    if (!kf.T_odom_body) kf.T_odom_body = T_odom_body;
  }
}

core::SE3 GraphState::PublishedPose(std::int64_t id, bool in_window) const {
  const KeyframeRecord& r = At(id).record;
  if (!in_window && r.T_world_body_global) return *r.T_world_body_global;
  return T_global_window_ ? *T_global_window_ * r.state.T_world_body : r.state.T_world_body;
}

std::optional<core::KeyframePose> GraphState::Publication(std::int64_t id, bool final,
                                                          bool in_window, double tolerance_m,
                                                          double tolerance_rad) {
  const core::SE3 pose = PublishedPose(id, in_window);
  KeyframeRecord& r = At(id).record;
  const bool moved = r.revision < 0 ||
                     (pose.translation - r.published.translation).norm() > tolerance_m ||
                     pose.rotation.angularDistance(r.published.rotation) > tolerance_rad;
  if (!moved && !final) return std::nullopt;
  if (moved) r.revision += 1;
  r.published = pose;
  core::KeyframePose p;
  p.id = r.id;
  p.stamp_ns = r.state.stamp_ns;
  p.T_world_body = pose;
  p.revision = r.revision;
  p.final = final;
  p.covariance = r.covariance;
  return p;
}

void GraphState::SetGlobalPose(std::int64_t id, const core::SE3& T_world_body) {
  At(id).record.T_world_body_global = T_world_body;
}

void GraphState::ClearGlobalEstimates() {
  for (auto& [id, e] : keyframes_) e.record.T_world_body_global.reset();
  T_global_window_.reset();
}

void GraphState::SetSharedBlock(BlockKind kind, const std::vector<double>& values, bool constant) {
  Shared& s = shared_[kind];
  s.values = values;
  s.constant = constant;
}

std::vector<double> GraphState::SharedBlock(BlockKind kind) const {
  auto it = shared_.find(kind);
  return it == shared_.end() ? std::vector<double>{} : it->second.values;
}

void GraphState::SetLandmark(std::int64_t id, const Eigen::Vector3d& bearing_inverse_depth) {
  landmarks_[id] = {bearing_inverse_depth.x(), bearing_inverse_depth.y(),
                    bearing_inverse_depth.z()};
}

std::optional<Eigen::Vector3d> GraphState::Landmark(std::int64_t id) const {
  auto it = landmarks_.find(id);
  if (it == landmarks_.end()) return std::nullopt;
  return Eigen::Vector3d(it->second[0], it->second[1], it->second[2]);
}

double* GraphState::Values(const BlockKey& key) {
  switch (key.kind) {
    case BlockKind::kPose: {
      auto it = keyframes_.find(key.id);
      return it == keyframes_.end() ? nullptr : it->second.pose.data();
    }
    case BlockKind::kSpeedBias: {
      auto it = keyframes_.find(key.id);
      return it == keyframes_.end() ? nullptr : it->second.speed_bias.data();
    }
    case BlockKind::kLandmark: {
      auto it = landmarks_.find(key.id);
      return it == landmarks_.end() ? nullptr : it->second.data();
    }
    default: {
      auto it = shared_.find(key.kind);
      return it == shared_.end() ? nullptr : it->second.values.data();
    }
  }
}

int GraphState::SizeOf(const BlockKey& key) const {
  switch (key.kind) {
    case BlockKind::kPose:
      return factors::kPoseSize;
    case BlockKind::kSpeedBias:
      return factors::kSpeedBiasSize;
    case BlockKind::kLandmark:
      return factors::kLandmarkSize;
    default: {
      auto it = shared_.find(key.kind);
      return it == shared_.end() ? 0 : static_cast<int>(it->second.values.size());
    }
  }
}

bool GraphState::IsPose(const BlockKey& key) const {
  return key.kind == BlockKind::kPose ||
         ((key.kind == BlockKind::kAlignment || key.kind == BlockKind::kExtrinsics) &&
          SizeOf(key) == factors::kPoseSize);
}

bool GraphState::IsConstant(const BlockKey& key) const {
  if (key.kind == BlockKind::kPose || key.kind == BlockKind::kSpeedBias ||
      key.kind == BlockKind::kLandmark)
    return false;
  auto it = shared_.find(key.kind);
  return it != shared_.end() && it->second.constant;
}

void GraphState::SetGeoAlignment(const frontends::GeoAlignment& alignment) {
  if (!alignment_) alignment_.emplace();
  alignment_->settings = alignment;
  alignment_->changed = true;
}

std::optional<frontends::GeoAlignment> GraphState::GeoAlignment() const {
  if (!alignment_) return std::nullopt;
  frontends::GeoAlignment a = alignment_->settings;
  // Once attached, the blocks hold the estimate; before, the values as set.
  if (alignment_->in_window && !alignment_->changed) {
    const std::vector<double> values = SharedBlock(BlockKind::kAlignment);
    const std::vector<double> offset = SharedBlock(BlockKind::kTimeOffset);
    if (!values.empty()) a.T_geo_world = AlignmentFromValues(values);
    if (!offset.empty()) a.time_offset_s = offset.at(0);
    const std::vector<double> scale = SharedBlock(BlockKind::kGeoScale);
    if (a.estimate_scale && !scale.empty()) a.scale = scale.at(0);
  }
  return a;
}

GraphState GraphState::CopyForSolve() const {
  GraphState copy;
  copy.keyframes_ = keyframes_;
  copy.id_of_stamp_ = id_of_stamp_;
  copy.next_id_ = next_id_;
  copy.shared_ = shared_;
  copy.landmarks_ = landmarks_;
  copy.alignment_ = alignment_;
  return copy;
}

GraphState GraphState::CopyPosesForSolve(std::int64_t until) const {
  GraphState copy;
  for (auto it = keyframes_.begin(); it != keyframes_.end() && it->first <= until; ++it) {
    copy.keyframes_.emplace_hint(copy.keyframes_.end(), *it);
    copy.id_of_stamp_.emplace(it->second.record.state.stamp_ns, it->first);
  }
  copy.next_id_ = next_id_;
  copy.shared_ = shared_;
  copy.alignment_ = alignment_;
  return copy;
}

void GraphState::NoteLoopFactor(std::int64_t a, std::int64_t b, const std::string& source,
                                const WindowFactor& factor) {
  loops_[{a, b, source}].push_back(factor.cost);
}

std::vector<std::shared_ptr<ceres::CostFunction>> GraphState::WithdrawLoop(
    std::int64_t a, std::int64_t b, const std::string& source) {
  auto it = loops_.find({a, b, source});
  if (it == loops_.end()) return {};
  std::vector<std::shared_ptr<ceres::CostFunction>> costs = std::move(it->second);
  loops_.erase(it);
  const auto made_for_it = [&costs](const WindowFactor& f) {
    return std::find(costs.begin(), costs.end(), f.cost) != costs.end();
  };
  archive_.erase(std::remove_if(archive_.begin(), archive_.end(), made_for_it), archive_.end());
  pose_graph_.erase(std::remove_if(pose_graph_.begin(), pose_graph_.end(), made_for_it),
                    pose_graph_.end());
  return costs;
}

void GraphState::AddSummaryEdge(WindowFactor edge, std::int64_t to_id) {
  pose_graph_.push_back(std::move(edge));
  summarized_until_ = to_id;
}

void GraphState::Commit(const GraphState& solved) {
  for (const auto& [id, e] : solved.keyframes_) {
    Entry& mine = At(id);
    mine.pose = e.pose;
    mine.speed_bias = e.speed_bias;
    mine.record.state = e.record.state;
  }
  for (const auto& [kind, s] : solved.shared_) shared_[kind].values = s.values;
  for (const auto& [id, values] : solved.landmarks_)
    if (landmarks_.count(id)) landmarks_[id] = values;
}

}  // namespace fieldslam::backends
