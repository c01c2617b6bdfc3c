#pragma once
/// The vegetation mapper of `fieldslam run` (mapping.mappers: vegetation): the keyframes' scans
/// kept like the terrain mapper's (a terrain::TerrainMapper inside, its keyframe voxel and range
/// from the `vegetation:` section: stems need centimetre points), placed with the newest poses
/// when the layers are written, the terrain layer's ground and DEM computed on them, then the
/// tree stage (tree_pipeline.hpp) and its files (tree_outputs.hpp). It also keeps each
/// keyframe's returns with the LiDAR's origin, so the DBH is refitted along the rays
/// (tree_rays.hpp), which a bare point cloud cannot give.

#include <map>
#include <string>
#include <vector>

#include "mappers/anchored_mapper.hpp"
#include "mappers/mapper_registry.hpp"
#include "mappers/terrain/terrain_mapper.hpp"
#include "mappers/vegetation/tree_rays.hpp"
#include "mappers/vegetation/vegetation_options.hpp"

namespace fieldslam::mappers::vegetation {

/// The vegetation mapper.
class VegetationMapper final : public AnchoredMapper {
 public:
  /// `terrain` is the `terrain:` section (its keyframe_voxel_m and max_range_m are replaced by
  /// the vegetation section's).
  VegetationMapper(terrain::TerrainOptions terrain, const VegetationOptions& options,
                   core::LoggerPtr logger);
  std::string name() const override { return "vegetation"; }
  void AddKeyframeData(const core::KeyframeData& data) override;
  void UpdatePoses(const std::vector<core::KeyframePose>& poses) override {
    AnchoredMapper::UpdatePoses(poses);
    ground_.UpdatePoses(poses);
  }
  LayerOutput WriteLayers(const LayerContext& ctx) override;

 private:
  /// One keyframe's returns (body frame, one per voxel, within range) and the LiDAR origin.
  struct KeyframeRays {
    std::vector<Eigen::Vector3f> points;
    Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  };
  static terrain::TerrainOptions ForVegetation(terrain::TerrainOptions t,
                                               const VegetationOptions& v);
  /// The stored returns placed like `cloud` (its frame and offset).
  RayPoints PlaceRays(const LayerContext& ctx, const terrain::PlacedCloud& cloud) const;

  terrain::TerrainMapper ground_;
  VegetationOptions options_;
  std::map<std::int64_t, KeyframeRays> rays_;
};

/// The vegetation mapper as a module (registered in mappers/mapper_registry.cpp).
MapperModule Module();

}  // namespace fieldslam::mappers::vegetation
