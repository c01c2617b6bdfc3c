#pragma once
/// The semantic map's files and figures: semantic_voxels.ply (voxel centres with class id and
/// class colour), semantic_classes.csv (per class: voxels, footprint area, volume), the fuel
/// density grid (fuel voxels per m^2 per density_cell_m cell) as semantic_fuel_density.png
/// (heat map with legend) and, when the run is georeferenced, semantic_fuel_density.tif
/// (GeoTIFF in the ENU frame of the geo origin).

#include <vector>

#include "mappers/mapper.hpp"
#include "mappers/semantic/class_table.hpp"
#include "mappers/semantic/semantic_options.hpp"
#include "mappers/semantic/semantic_voxel_map.hpp"

namespace fieldslam::mappers::semantic {

/// Per-class statistics of a voxel map.
struct ClassStatistics {
  int id = 0;
  std::size_t voxels = 0;  ///< Voxels of the class.
  double area_m2 = 0.0;    ///< Footprint: distinct voxel columns of the class x voxel^2.
  double volume_m3 = 0.0;  ///< voxels x voxel^3.
};

/// The statistics of every class of the table (zeros included), by id.
std::vector<ClassStatistics> Statistics(const std::vector<SemanticVoxel>& voxels,
                                        const ClassTable& table, double voxel_m);

/// Writes the files into ctx.out_dir; `voxels` are in the world frame.
LayerOutput WriteSemanticOutputs(const LayerContext& ctx, const SemanticOptions& options,
                                 const ClassTable& table, const std::vector<SemanticVoxel>& voxels);

}  // namespace fieldslam::mappers::semantic
