#pragma once
/// The terrain mapper: keeps each keyframe's deskewed scan (body frame, voxel-downsampled to
/// keyframe_voxel_m) and, when asked for its layers, places them with the newest keyframe
/// poses, merges them into voxel centroids of the same edge (so a loop closure or GNSS revision
/// re-places the terrain instead of smearing it), runs the terrain layer (terrain_pipeline.hpp) on
/// the merged cloud and writes its files (terrain_outputs.hpp). A georeferenced run's points are
/// taken to UTM (zone of the geo origin; the GeoTIFFs carry EPSG 326zz/327zz); otherwise the
/// rasters are in the run's world frame, named as a local frame in the GeoTIFFs.

#include <cstdint>
#include <map>
#include <vector>

#include "mappers/anchored_mapper.hpp"
#include "mappers/mapper_registry.hpp"
#include "mappers/terrain/terrain_geotiff.hpp"
#include "mappers/terrain/terrain_options.hpp"
#include "mappers/terrain/terrain_pipeline.hpp"

namespace fieldslam::mappers::terrain {

/// The merged cloud of a run in the rasters' frame.
struct PlacedCloud {
  std::vector<Eigen::Vector3f> points;  ///< Points minus crs.offset, m.
  RasterCrs crs;                        ///< The frame and the offset.
  std::size_t keyframes = 0;            ///< Keyframes placed.
};

/// The terrain mapper.
class TerrainMapper final : public AnchoredMapper {
 public:
  TerrainMapper(const TerrainOptions& options, core::LoggerPtr logger);
  std::string name() const override { return "terrain"; }
  void AddKeyframeData(const core::KeyframeData& data) override;
  LayerOutput WriteLayers(const LayerContext& ctx) override;

  /// The keyframes' points placed with the newest poses, in UTM when ctx is georeferenced.
  PlacedCloud Place(const LayerContext& ctx) const;
  /// The terrain of the placed cloud (as WriteLayers computes it).
  TerrainResult Compute(const PlacedCloud& cloud) const;

 private:
  TerrainOptions options_;
  std::map<std::int64_t, std::vector<Eigen::Vector3f>> clouds_;  // body frame, downsampled
};

/// The terrain mapper as a module (registered in mappers/mapper_registry.cpp).
MapperModule Module();

}  // namespace fieldslam::mappers::terrain
