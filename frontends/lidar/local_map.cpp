#include "frontends/lidar/local_map.hpp"

namespace fieldslam::frontends::lidar {

LocalMap::LocalMap(const LocalMapOptions& options)
    : options_(options), voxels_(options.voxel_size_m, options.max_points_per_voxel) {
  voxels_.SetOctantSearch(options.octant_search);
  voxels_.SetLineRejection(options.line_rejection_ratio);
}

void LocalMap::AddKeyframe(std::int64_t id, const core::SE3& T_map_keyframe) {
  chunks_[id].T_map_keyframe = T_map_keyframe;
  current_id_ = id;
}

std::size_t LocalMap::Integrate(const std::vector<Eigen::Vector3d>& points_scan,
                                const core::SE3& T_map_scan) {
  if (current_id_ < 0) AddKeyframe(0, T_map_scan);
  std::vector<Eigen::Vector3d> points_map;
  points_map.reserve(points_scan.size());
  const Eigen::Matrix3d R = T_map_scan.rotation.toRotationMatrix();
  for (const auto& p : points_scan) points_map.push_back(R * p + T_map_scan.translation);
  accepted_.clear();
  voxels_.AddPoints(points_map, &accepted_);
  Chunk& chunk = chunks_[current_id_];
  const core::SE3 T_keyframe_map = chunk.T_map_keyframe.Inverse();
  const Eigen::Matrix3d R_km = T_keyframe_map.rotation.toRotationMatrix();
  for (const auto& p : accepted_) {
    chunk.points_keyframe.push_back((R_km * p + T_keyframe_map.translation).cast<float>());
  }
  return accepted_.size();
}

void LocalMap::RemoveFarFrom(const Eigen::Vector3d& origin_map) {
  last_origin_ = origin_map;
  voxels_.RemoveFarFrom(origin_map, options_.max_distance_m);
  const double chunk_limit = 2.0 * options_.max_distance_m;
  for (auto it = chunks_.begin(); it != chunks_.end();) {
    const bool far = (it->second.T_map_keyframe.translation - origin_map).norm() > chunk_limit;
    if (far && it->first != current_id_) {
      it = chunks_.erase(it);
    } else {
      ++it;
    }
  }
}

std::size_t LocalMap::UpdatePoses(const std::map<std::int64_t, core::SE3>& T_map_keyframe) {
  std::size_t replaced = 0;
  for (const auto& [id, pose] : T_map_keyframe) {
    auto it = chunks_.find(id);
    if (it == chunks_.end()) continue;
    it->second.T_map_keyframe = pose;
    ++replaced;
  }
  if (replaced == 0) return 0;
  voxels_.Clear();
  std::vector<Eigen::Vector3d> points_map;
  for (const auto& [id, chunk] : chunks_) {
    const Eigen::Matrix3d R = chunk.T_map_keyframe.rotation.toRotationMatrix();
    points_map.clear();
    points_map.reserve(chunk.points_keyframe.size());
    for (const auto& p : chunk.points_keyframe) {
      points_map.push_back(R * p.cast<double>() + chunk.T_map_keyframe.translation);
    }
    voxels_.AddPoints(points_map);
  }
  auto current = chunks_.find(current_id_);
  if (current != chunks_.end() && T_map_keyframe.count(current_id_) > 0) {
    // The caller re-expresses its own pose; the map radius follows the revised keyframe.
    last_origin_ = current->second.T_map_keyframe.translation;
  }
  voxels_.RemoveFarFrom(last_origin_, options_.max_distance_m);
  return replaced;
}

void LocalMap::Clear() {
  voxels_.Clear();
  chunks_.clear();
  current_id_ = -1;
}

const core::SE3* LocalMap::KeyframePose(std::int64_t id) const {
  auto it = chunks_.find(id);
  return it == chunks_.end() ? nullptr : &it->second.T_map_keyframe;
}

}  // namespace fieldslam::frontends::lidar
