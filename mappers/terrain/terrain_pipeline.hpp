#pragma once
/// The terrain layer from one point cloud, as an algorithm box: statistical outlier removal,
/// Cloth Simulation Filter, DEM (mean ground height) and DSM (highest point) with hole filling,
/// slope and roughness, the ground mesh with its fit, and both traversability rasters.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/logger.hpp"
#include "io/raster_io.hpp"
#include "mappers/terrain/cloth_filter.hpp"
#include "mappers/terrain/ground_mesh.hpp"
#include "mappers/terrain/outlier_filter.hpp"
#include "mappers/terrain/terrain_options.hpp"

namespace fieldslam::mappers::terrain {

/// Seconds spent per stage.
struct TerrainTimings {
  double sor_s = 0.0;
  double csf_s = 0.0;
  double rasters_s = 0.0;
  double mesh_s = 0.0;
  double traversability_s = 0.0;
};

/// Everything the layer computed (rasters in the points' frame; NaN cells are empty).
struct TerrainResult {
  std::vector<Eigen::Vector3f> points;  ///< The points kept by the outlier filter.
  std::vector<std::uint8_t> ground;     ///< 1 per ground point of `points`.
  std::size_t input_points = 0;         ///< Finite points given.
  std::size_t dropped_non_finite = 0;   ///< NaN/inf points dropped (warned about).
  std::size_t outliers = 0;             ///< Removed by the outlier filter.
  std::size_t ground_points = 0;        ///< Points classified ground.
  int csf_iterations = 0;               ///< Cloth simulation steps.
  bool csf_converged = false;           ///< The cloth settled before the step limit.
  std::size_t voted_to_non_ground = 0;  ///< Ground points the vote made non-ground (vote.*).
  std::size_t voted_to_ground = 0;      ///< Non-ground points the vote made ground.
  Cloth cloth;                          ///< The settled cloth.
  io::GridRaster dem, dsm;              ///< Heights, m (holes filled up to the fill distance).
  std::vector<std::uint8_t> dem_filled, dsm_filled;  ///< 1 per cell filled by interpolation.
  io::GridRaster slope_deg;                          ///< Slope of the DEM, degrees.
  io::GridRaster roughness_m;  ///< Std of ground residuals to a local plane, m.
  io::GridRaster heuristic;    ///< Heuristic traversability, 0 / 1.
  io::GridRaster fuzzy;        ///< Fuzzy traversability in [0, 1].
  io::GridRaster fuzzy_cost;   ///< 1 - fuzzy.
  GroundMesh mesh;             ///< Ground mesh with MAE / RMSE.
  TerrainTimings timings;
  /// Fraction of the kept points that are ground.
  double GroundFraction() const {
    return points.empty() ? 0.0
                          : static_cast<double>(ground_points) / static_cast<double>(points.size());
  }
};

/// Runs the layer. Non-finite points are dropped with a warning; a grid cell larger than the
/// cloud gives a one-cell grid with a warning. Throws core::Error: kInput when no finite point
/// is left (the message starts "no finite points"), kInvalidArgument for a cell size that is
/// not positive or a grid over 400 million cells, kConfig for a bad fuzzy membership.
TerrainResult ComputeTerrain(std::vector<Eigen::Vector3f> points, const TerrainOptions& options,
                             core::Logger& logger);

}  // namespace fieldslam::mappers::terrain
