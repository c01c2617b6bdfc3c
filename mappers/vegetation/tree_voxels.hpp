#pragma once
/// A sparse voxel index over (a subset of) a point cloud, and Euclidean clustering on it: two
/// points closer than the voxel edge always lie in the same or adjacent voxels, so the connected
/// components of the occupied voxels under 26-connectivity join every pair closer than the edge
/// (and some up to 2 sqrt(3) edges apart). Linear in the points, where a k-d tree radius search
/// on a terrestrial scan (millimetre spacing) visits hundreds of neighbours per point.

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace fieldslam::mappers::vegetation {

/// Occupied voxels of edge `voxel_m` and the points in each.
class VoxelIndex {
 public:
  /// Indexes points[i] for i in `subset` (all points when `subset` is empty).
  VoxelIndex(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>& subset,
             double voxel_m);

  /// Number of occupied voxels.
  int Cells() const { return static_cast<int>(cell_points_.size()); }
  /// Indices (into the points) of voxel `cell`'s points.
  const std::vector<std::uint32_t>& Points(int cell) const { return cell_points_[cell]; }
  /// Integer coordinates of voxel `cell`.
  const Eigen::Vector3i& Key(int cell) const { return keys_[cell]; }
  /// Mean of voxel `cell`'s points, m.
  const Eigen::Vector3f& Centroid(int cell) const { return centroids_[cell]; }
  /// The occupied voxels within `steps` voxels per axis of `cell` (itself excluded).
  std::vector<int> Neighbours(int cell, int steps) const;
  /// The voxel holding `p`, or -1.
  int Find(const Eigen::Vector3f& p) const;

 private:
  static std::uint64_t Pack(const Eigen::Vector3i& k);
  double voxel_m_;
  std::unordered_map<std::uint64_t, int> lookup_;
  std::vector<Eigen::Vector3i> keys_;
  std::vector<Eigen::Vector3f> centroids_;
  std::vector<std::vector<std::uint32_t>> cell_points_;
};

/// Euclidean clusters (gap `gap_m`, see the file comment) of points[subset]: lists of point
/// indices, largest first.
std::vector<std::vector<std::uint32_t>> EuclideanClusters(
    const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>& subset,
    double gap_m);

}  // namespace fieldslam::mappers::vegetation
