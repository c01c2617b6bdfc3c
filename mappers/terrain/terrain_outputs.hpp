#pragma once
/// The terrain layer's files, written into one folder:
///   terrain_dem.tif, terrain_dsm.tif          heights (m), holes filled up to the fill distance
///   terrain_dem_filled.tif, ..._dsm_filled    1 where the height was interpolated, else 0
///   terrain_slope.tif, terrain_roughness.tif  slope of the DEM (deg), roughness (m)
///   terrain_trav_heuristic.tif                point-ratio heuristic, 0 / 1 (1 m cells)
///   terrain_trav_fuzzy.tif, ..._cost_fuzzy    fuzzy traversability in [0, 1] and 1 - it
///   terrain_*.png                             hillshades of DEM and DSM, heat maps of the rest
///   terrain_classified.ply                    points with class 2 (ground) / 1 (non-ground)
///   terrain_mesh.ply                          the ground mesh
///   terrain_summary.json                      the figures below and the CRS
/// GeoTIFFs carry the CRS and nodata (terrain_geotiff.hpp).

#include <string>

#include "mappers/mapper.hpp"
#include "mappers/terrain/terrain_geotiff.hpp"
#include "mappers/terrain/terrain_options.hpp"
#include "mappers/terrain/terrain_pipeline.hpp"

namespace fieldslam::mappers::terrain {

/// The layer's figures (ground fraction, DEM extent, mesh MAE / RMSE, traversable fractions,
/// timings) as LayerFigures.
std::vector<LayerFigure> TerrainFigures(const TerrainResult& result);

/// Writes every file into `dir` (exists) and returns them with the figures. Throws core::Error
/// naming the file that cannot be written.
LayerOutput WriteTerrainOutputs(const TerrainResult& result, const TerrainOptions& options,
                                const RasterCrs& crs, const std::string& dir);

}  // namespace fieldslam::mappers::terrain
