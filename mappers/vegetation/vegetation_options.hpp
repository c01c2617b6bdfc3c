#pragma once
/// Options of the vegetation layer (`vegetation:` section): the tree stage (`trees:`,
/// tree_options.hpp) and the plant stage (`plants:`, plant_pipeline.hpp). Both stand on the
/// terrain layer's ground and DEM, configured in the `terrain:` section.

#include "core/config.hpp"
#include "mappers/vegetation/plant_options.hpp"
#include "mappers/vegetation/tree_options.hpp"

namespace fieldslam::mappers::vegetation {

/// The `vegetation:` section.
struct VegetationOptions {
  TreeOptions trees;               ///< Tree stage.
  PlantOptions plants;             ///< Plant stage (plant_options.hpp).
  double keyframe_voxel_m = 0.02;  ///< Mapper: keyframe scans are voxel-downsampled to this, m.
  double max_range_m = 20.0;       ///< Mapper: returns farther from the body are dropped, m.

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("keyframe_voxel_m", keyframe_voxel_m,
            Spec("m",
                 "run mapper: each keyframe's scan is voxel-downsampled to this (stems need "
                 "centimetres)")
                .Range(0.001, 10));
    v.Field("max_range_m", max_range_m,
            Spec("m",
                 "run mapper: returns farther than this from the keyframe's body are dropped "
                 "(0: keep all)")
                .Min(0.0));
    v.Section("trees", trees,
              "trees: stems, DBH, instances, density (orchard paper; docs/VEGETATION.md)");
    v.Section("plants", plants,
              "plants: ground plane, clusters, crop/weed, spray plan (selective-spraying paper)");
  }
};

}  // namespace fieldslam::mappers::vegetation
