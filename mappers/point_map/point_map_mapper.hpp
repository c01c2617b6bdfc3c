#pragma once
/// The point map: the keyframes' deskewed scans, each voxel-downsampled in its body frame when
/// it arrives, placed with the newest keyframe poses and merged into one voxel-downsampled map
/// when asked (point_map.ply and point_map.pcd). The merge grid is anchored to the first placed
/// keyframe, so a revision that moves every keyframe by one rigid transform moves the map by
/// exactly that transform.

#include <cstdint>
#include <map>
#include <vector>

#include "core/config.hpp"
#include "mappers/anchored_mapper.hpp"
#include "mappers/mapper_registry.hpp"

namespace fieldslam::mappers::point_map {

/// `point_map:` section.
struct PointMapOptions {
  double voxel_m = 0.2;   ///< Voxel edge of the map, m.
  bool write_ply = true;  ///< Write point_map.ply.
  bool write_pcd = true;  ///< Write point_map.pcd.

  void Visit(core::ConfigVisitor& v) {
    v.Field(
        "voxel_m", voxel_m,
        core::Spec("m", "voxel edge of the map (one point, the centroid, per voxel)").Min(0.01));
    v.Field("write_ply", write_ply, core::Spec("", "write point_map.ply (binary)"));
    v.Field("write_pcd", write_pcd, core::Spec("", "write point_map.pcd (binary)"));
  }
};

/// Centroids of the points per voxel of edge `voxel_m` (axes of the points' frame).
std::vector<Eigen::Vector3d> VoxelCentroids(const std::vector<Eigen::Vector3d>& points,
                                            double voxel_m);

/// The point-map mapper.
class PointMapMapper final : public AnchoredMapper {
 public:
  PointMapMapper(const PointMapOptions& options, core::LoggerPtr logger);
  std::string name() const override { return "point_map"; }
  void AddKeyframeData(const core::KeyframeData& data) override;
  LayerOutput WriteLayers(const LayerContext& ctx) override;

  /// The map placed with the newest poses (world, m); `placed` counts the keyframes in it.
  std::vector<Eigen::Vector3d> WorldPoints(std::size_t* placed = nullptr) const;
  /// Keyframes with data.
  std::size_t keyframes() const { return clouds_.size(); }

 private:
  PointMapOptions options_;
  std::map<std::int64_t, std::vector<Eigen::Vector3f>> clouds_;  // body frame, downsampled
};

/// The point_map mapper as a module: name, config sections, factory (registered in
/// mappers/mapper_registry.cpp).
MapperModule Module();

}  // namespace fieldslam::mappers::point_map
