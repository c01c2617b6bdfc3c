#pragma once
/// LocalMap: the VoxelHashMap the odometry registers against, with its content anchored to
/// keyframes so that revised keyframe poses re-place it.
///
/// Every point the voxel map accepts is also kept in the chunk of the keyframe current when it
/// was added, in that keyframe's frame. UpdatePoses(revised T_map_keyframe) replaces the poses
/// and rebuilds the voxel map from the chunks (in insertion order), so a loop closure or GNSS
/// correction from the backend moves the map instead of smearing it. Chunks whose keyframe is
/// more than twice the map radius away are dropped; the voxel map keeps the radius.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <vector>

#include "core/config.hpp"
#include "core/se3.hpp"
#include "frontends/lidar/voxel_hash_map.hpp"

namespace fieldslam::frontends::lidar {

/// Options of the local map.
struct LocalMapOptions {
  double voxel_size_m = 1.0;          ///< Voxel edge of the map, m.
  int max_points_per_voxel = 30;      ///< Capacity of one voxel, points.
  double max_distance_m = 100.0;      ///< Voxels farther from the current pose are dropped, m.
  bool octant_search = true;          ///< Search 2x2x2 voxels per query, not 3x3x3.
  double line_rejection_ratio = 0.0;  ///< Middle/largest PCA eigenvalue of a line (0: off), 1.

  void Visit(core::ConfigVisitor& v) {
    v.Field("voxel_size_m", voxel_size_m,
            core::Spec("m", "voxel edge of the local map").Range(0.05, 10.0));
    v.Field("max_points_per_voxel", max_points_per_voxel,
            core::Spec("", "points kept per voxel at most").Range(1, 255));
    v.Field("max_distance_m", max_distance_m,
            core::Spec("m", "map content farther from the current pose is dropped").Min(1.0));
    v.Field("octant_search", octant_search,
            core::Spec("",
                       "nearest neighbours from the 2x2x2 voxels around a query (exact "
                       "within half a voxel) instead of 3x3x3"));
    v.Field("line_rejection_ratio", line_rejection_ratio,
            core::Spec("",
                       "a voxel whose middle PCA eigenvalue is below this fraction of the "
                       "largest is a line of points (one ring of a sparse sensor), not a plane: "
                       "it gets no normal and no point-to-plane match (0: off)")
                .Range(0.0, 1.0));
  }
};

/// The keyframe-anchored local map.
class LocalMap {
 public:
  /// An empty map.
  explicit LocalMap(const LocalMapOptions& options);

  /// Starts anchoring new points to keyframe `id` at T_map_keyframe.
  void AddKeyframe(std::int64_t id, const core::SE3& T_map_keyframe);
  /// Adds a scan's points (scan frame, m) at T_map_scan; returns the number accepted.
  /// Without a keyframe yet, the scan itself becomes keyframe 0.
  std::size_t Integrate(const std::vector<Eigen::Vector3d>& points_scan,
                        const core::SE3& T_map_scan);
  /// Drops content farther than max_distance_m from `origin_map` (m).
  void RemoveFarFrom(const Eigen::Vector3d& origin_map);
  /// Replaces the poses of the keyframes named in `T_map_keyframe` and rebuilds the map.
  /// Unknown ids are ignored; returns how many keyframes were re-placed.
  std::size_t UpdatePoses(const std::map<std::int64_t, core::SE3>& T_map_keyframe);
  /// Removes everything.
  void Clear();

  /// The voxel map to register against.
  const VoxelHashMap& voxels() const { return voxels_; }
  /// The map's points for export (map frame, m).
  std::vector<Eigen::Vector3d> Points() const { return voxels_.Points(); }
  /// Pose of a stored keyframe, or nullptr.
  const core::SE3* KeyframePose(std::int64_t id) const;
  /// Number of keyframes whose content is kept.
  std::size_t NumKeyframes() const { return chunks_.size(); }

 private:
  struct Chunk {
    core::SE3 T_map_keyframe;
    std::vector<Eigen::Vector3f> points_keyframe;  // Accepted points in the keyframe frame.
  };

  LocalMapOptions options_;
  VoxelHashMap voxels_;
  std::map<std::int64_t, Chunk> chunks_;
  std::int64_t current_id_ = -1;
  Eigen::Vector3d last_origin_ = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> accepted_;  // Scratch.
};

}  // namespace fieldslam::frontends::lidar
