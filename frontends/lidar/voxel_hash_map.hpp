#pragma once
/// VoxelHashMap: the local map of the LiDAR frontend, a hash of voxels holding at most
/// `max_points_per_voxel` measured points each (KISS-ICP, Vizzo et al. 2023, sec. III-C).
///
/// A new point enters a voxel that is not full and has no point closer than
/// sqrt(voxel^2 / max_points) (so a voxel keeps a spread of its surface, not one spot).
/// Nearest-neighbour queries search the 2x2x2 voxels around the query when the search radius is
/// at most half a voxel (exact for that radius) and the 3x3x3 block otherwise (exact up to one
/// voxel); with SetOctantSearch(true) always the 2x2x2 block (exact within half a voxel, the
/// nearest of those 8 voxels beyond: 3.4x fewer lookups, enough for point-to-plane ICP). Either
/// way the query's own voxel is searched first, and another only when its box is nearer than the
/// best point found so far (the same answer, most lookups skipped once ICP has converged). Points
/// are stored as float in map coordinates, m. Each voxel also caches the normal of its points (PCA,
/// smallest eigenvector) when they are planar (at least 4 points, smallest spread below a tenth of
/// the middle one); it is recomputed only for voxels that gain points. With
/// SetLineRejection(ratio) a voxel whose middle eigenvalue is below `ratio` times the largest is
/// a line, not a plane, and gets no normal: a sparse sensor's ring crosses a voxel as one row of
/// points, and the "normal" of that row is set by the range noise along the line of sight, so it
/// turns with the viewpoint. Matched from a nearby pose, such rows pull the scan towards the pose
/// they were seen from; along a canal such rows shorten the registered steps (docs/LIDAR_CANAL.md).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "frontends/lidar/voxel_index.hpp"

namespace fieldslam::frontends::lidar {

/// Result of a nearest-neighbour query.
struct Neighbor {
  bool found = false;                                ///< A map point lies within the radius.
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< The closest map point, m.
  double distance2 = 0.0;                            ///< Squared distance to it, m^2.
  std::uint32_t voxel = 0;                           ///< Internal voxel index of the point.
  bool planar = false;                               ///< The voxel's points form a plane.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< Unit normal of that plane (if planar).
};

/// A bounded-points-per-voxel point map.
class VoxelHashMap {
 public:
  /// Voxels of edge voxel_size_m (m) holding at most max_points_per_voxel points.
  VoxelHashMap(double voxel_size_m, int max_points_per_voxel);

  /// Adds points given in map coordinates (m); appends the points accepted to `accepted`.
  void AddPoints(const std::vector<Eigen::Vector3d>& points_map,
                 std::vector<Eigen::Vector3d>* accepted = nullptr);
  /// Drops voxels whose first point is farther than max_distance_m (m) from origin_map.
  void RemoveFarFrom(const Eigen::Vector3d& origin_map, double max_distance_m);
  /// Removes every point.
  void Clear();
  /// Always search the 2x2x2 block (see above).
  void SetOctantSearch(bool octant_only) { octant_only_ = octant_only; }
  /// Voxels whose middle PCA eigenvalue is below `ratio` times the largest get no normal (a line
  /// of points; see above); 0 (the default) keeps every planar voxel. Applies to voxels that gain
  /// points from now on.
  void SetLineRejection(double ratio) { line_rejection_ratio_ = ratio; }

  /// The map point closest to query_map within max_distance_m (m).
  Neighbor ClosestNeighbor(const Eigen::Vector3d& query_map, double max_distance_m) const;
  /// The planar voxel among the 2x2x2 around the query whose centroid is closest (within
  /// max_distance_m, m): point = centroid, normal = its plane (a Gaussian-voxel style match).
  Neighbor ClosestPlane(const Eigen::Vector3d& query_map, double max_distance_m) const;
  /// The points of the voxel a Neighbor was found in (map coordinates, m).
  void VoxelPoints(std::uint32_t voxel, std::vector<Eigen::Vector3d>* out) const;

  /// Every point of the map, m.
  std::vector<Eigen::Vector3d> Points() const;
  /// True when the map holds no point.
  bool Empty() const { return counts_.empty(); }
  /// Number of occupied voxels.
  std::size_t NumVoxels() const { return counts_.size(); }
  /// Number of points.
  std::size_t NumPoints() const;
  /// Voxel edge, m.
  double voxel_size() const { return voxel_size_; }
  /// Capacity of one voxel, points.
  int max_points_per_voxel() const { return max_points_; }

 private:
  void UpdateNormal(std::size_t voxel);
  void SearchVoxel(const Eigen::Vector3i& c, const Eigen::Vector3f& q, Neighbor* best,
                   float* best_d2) const;

  double voxel_size_;
  double inv_voxel_size_;
  int max_points_;
  bool octant_only_ = false;
  double line_rejection_ratio_ = 0.0;
  float min_point_distance2_;
  VoxelIndex index_;
  std::vector<Eigen::Vector3f> points_;   // Voxel v owns [v * max_points_, v * max_points_ + n).
  std::vector<std::uint8_t> counts_;      // Points in each voxel.
  std::vector<VoxelKey> keys_;            // Key of each voxel.
  std::vector<Eigen::Vector3f> normals_;  // Unit normal per voxel, zero when not planar.
  std::vector<Eigen::Vector3f> means_;    // Centroid per voxel (valid when planar).
  std::vector<std::uint8_t> dirty_;       // Voxel gained points in the current AddPoints.
  std::vector<std::uint32_t> touched_;    // Scratch: voxels that gained points.
};

}  // namespace fieldslam::frontends::lidar
