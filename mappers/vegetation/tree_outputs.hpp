#pragma once
/// The tree stage's files, written into one folder:
///   trees.csv                  one row per tree (tree_pipeline.hpp's Tree; coordinates in the CRS)
///   trees.geojson              the stems as points (WGS84 when the CRS has an EPSG code)
///   trees_density.tif / .png   kernel density of trees per hectare (GeoTIFF, heat map + legend)
///   vegetation_instances.ply   every point with `class` (2 ground, 1 low non-ground, 4 vegetation
///                              of no tree, 5 tree) and `instance` (the tree id, 0 none)
/// A result without trees still writes every file (headers only, an empty collection, a zero
/// density), and its message goes into the GeoJSON's note, so a reader sees why.

#include <string>

#include "mappers/mapper.hpp"
#include "mappers/terrain/terrain_geotiff.hpp"
#include "mappers/vegetation/tree_pipeline.hpp"

namespace fieldslam::mappers::vegetation {

/// The stage's figures (trees, DBH fitted, mean density, threshold, timings).
std::vector<LayerFigure> TreeFigures(const TreeResult& result);

/// Writes the files into `dir` (exists); `terrain` is the result `result` came from. Throws
/// core::Error naming the file that cannot be written.
LayerOutput WriteTreeOutputs(const std::string& dir, const TreeResult& result,
                             const terrain::TerrainResult& terrain, const terrain::RasterCrs& crs);

}  // namespace fieldslam::mappers::vegetation
