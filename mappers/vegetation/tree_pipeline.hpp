#pragma once
/// The tree stage of the vegetation layer, as an algorithm box on the terrain layer's result
/// (mappers/terrain: ground, DEM, ground-mesh RMSE):
///   1. vegetation = points higher above the DEM than the above-ground threshold
///      (3 x the ground fit's RMSE by default, the orchard paper's rule);
///   2. stems in a height slice, position and DBH by circle fit at breast height (tree_stems);
///   3. tree instances by stem-seeded region growing (tree_segmentation);
///   4. per tree: planar centroid, height, crown radius;
///   5. the kernel density map of trees per hectare (tree_density).
/// A plot where a stage finds nothing (no ground, no vegetation, no stem) is not an error: the
/// result says so in `status` and `message` and holds no trees.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/logger.hpp"
#include "mappers/terrain/terrain_pipeline.hpp"
#include "mappers/vegetation/tree_density.hpp"
#include "mappers/vegetation/tree_options.hpp"
#include "mappers/vegetation/tree_stems.hpp"

namespace fieldslam::mappers::vegetation {

/// One tree.
struct Tree {
  int id = 0;                                          ///< 1..n, the instance label.
  Eigen::Vector2d stem = Eigen::Vector2d::Zero();      ///< Stem position at breast height, m.
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< Planar centroid of its points, m.
  double z_base_m = 0.0;                               ///< DEM height at the stem, m.
  double dbh_m = 0.0;           ///< Diameter at breast height, m; NaN when not fitted.
  double dbh_rmse_m = 0.0;      ///< RMS residual of the circle fit, m (NaN without DBH).
  double dbh_arc_deg = 0.0;     ///< Arc of the stem the fit saw, deg.
  std::size_t dbh_points = 0;   ///< Points of the breast-height band.
  double height_m = 0.0;        ///< Highest point above the DEM, m.
  double crown_radius_m = 0.0;  ///< Crown radius, m (NaN when no crown point was seen).
  std::size_t points = 0;       ///< Points of the instance.
  std::size_t stem_points = 0;  ///< Points of its stem in the slice.
};

/// What the stage found.
enum class TreeStatus { kOk, kNoGround, kNoVegetation, kNoStems };

/// Seconds per stage.
struct TreeTimings {
  double normalize_s = 0, stems_s = 0, grow_s = 0, attributes_s = 0, density_s = 0;
};

/// The tree stage's result.
struct TreeResult {
  TreeStatus status = TreeStatus::kOk;
  std::string message;                      ///< Why there are no trees ("" when kOk).
  double threshold_m = 0.0;                 ///< Above-ground threshold used, m.
  double ground_rmse_m = 0.0;               ///< The ground fit's RMSE it came from, m.
  std::size_t outside_dem = 0;              ///< Points with no DEM height under them.
  std::vector<Eigen::Vector3f> vegetation;  ///< The vegetation points (terrain frame).
  std::vector<float> height;                ///< Their heights above the DEM, m.
  std::vector<std::uint32_t> source;        ///< Their indices in the terrain's points.
  std::vector<std::int32_t> instance;       ///< Their tree id (0: none).
  StemDetection stems;                      ///< Stem detection and its diagnostics.
  std::vector<Tree> trees;
  TreeDensity density;      ///< Trees per hectare over the DEM's grid (zero without trees).
  double plot_area_ha = 0;  ///< DEM cells with a height, ha.
  TreeTimings timings;
};

/// Runs the stage on `terrain`'s points (see the file comment).
TreeResult DetectTrees(const terrain::TerrainResult& terrain, const TreeOptions& options,
                       core::Logger& logger);

/// "ok", "no_ground", "no_vegetation" or "no_stems".
const char* TreeStatusName(TreeStatus status);

}  // namespace fieldslam::mappers::vegetation
