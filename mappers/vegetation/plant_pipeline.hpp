#pragma once
/// The plant stage of the vegetation layer, after the selective-spraying paper (a sonar on a
/// gantry over crop rows): points -> voxel grid (one point per grid_m cell) -> RANSAC ground
/// plane (ransac_iterations, ransac_threshold_m) removed -> radius outlier removal (fewer than
/// outlier_min_neighbours within outlier_radius_m: noise) -> Euclidean clusters (cluster_gap_m)
/// -> clusters split at prominent height peaks (plant_split.hpp; not in the paper: touching
/// plants, and gaps the sonar's cone closes) -> one plant per cluster at its 3-D centroid ->
/// crop or weed by row membership
/// (plant_rows.hpp) -> spray targets, spray plan and liquid saving (plant_spray.hpp). PCL
/// provides the grid, the plane, the filter and the clustering.
///
/// Bad input never throws: no points, no ground plane, only clusters too wide to be plants
/// (a single cluster of everything) or no plants above the ground give an empty result whose
/// `status` says why; the outputs are then written empty with that note.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/geodesy.hpp"
#include "core/logger.hpp"
#include "mappers/mapper.hpp"
#include "mappers/terrain/terrain_geotiff.hpp"
#include "mappers/vegetation/plant_options.hpp"
#include "mappers/vegetation/plant_rows.hpp"
#include "mappers/vegetation/plant_spray.hpp"

namespace fieldslam::mappers::vegetation {

/// One detected plant.
struct Plant {
  int id = 0;                                          ///< Instance id (PLY `instance`).
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< 3-D centroid of its points, m.
  double height_m = 0.0;                               ///< Top above the ground plane, m.
  double width_m = 0.0;                                ///< Largest x-y extent, m.
  int points = 0;                                      ///< Gridded points in the cluster.
  bool crop = false;                                   ///< On a row line (else a weed).
  int row = -1;                 ///< Row index (rows ordered by offset), -1 for weeds.
  double row_distance_m = 0.0;  ///< Distance to the nearest row line.
  Eigen::Vector2d spray_target = Eigen::Vector2d::Zero();  ///< Centroid + valve offset, m.
};

/// Point labels of PlantResult::labels besides plant ids (>= 0).
inline constexpr int kPlantGround = -1;  ///< Ground plane inlier (or below it).
inline constexpr int kPlantNoise = -2;   ///< Radius outlier, small or over-wide cluster.

/// What the plant stage found, with its diagnostics.
struct PlantResult {
  std::vector<Plant> plants;            ///< Plants, by id.
  std::vector<PlantRow> rows;           ///< Crop rows used (given or estimated).
  SprayPlan spray;                      ///< Spray plan and liquid saving.
  std::vector<Eigen::Vector3f> points;  ///< The gridded points, m (same frame as the input).
  std::vector<int> labels;              ///< Per gridded point: plant id, kPlantGround, kPlantNoise.
  Eigen::Vector4d ground_plane = Eigen::Vector4d::Zero();  ///< n.p + d = 0, n up, unit.
  bool has_ground = false;                                 ///< A ground plane was found.
  std::size_t input_points = 0;                            ///< Points given (finite).
  std::size_t ground_points = 0;  ///< Gridded points on or below the ground plane.
  std::size_t noise_points = 0;   ///< Gridded points removed as noise.
  std::size_t wide_clusters = 0;  ///< Clusters rejected as wider than a plant.
  std::size_t crops = 0;          ///< Plants on a row.
  std::size_t weeds = 0;          ///< Plants off the rows.
  double seconds = 0.0;           ///< Wall time of DetectPlants, s.
  std::string status;             ///< Empty when plants were found, else why the result is empty.
};

/// Runs the pipeline on `points` (a local metric frame, z up; non-finite points are dropped
/// with a warning). Never throws for bad data (see above); warnings go to `logger`. Throws
/// kConfig naming the key for a valve offset that is not 2 finite numbers or a non-finite row
/// offset.
PlantResult DetectPlants(std::vector<Eigen::Vector3f> points, const PlantOptions& options,
                         core::Logger& logger);

/// The plant figures of the summary (counts, liquid saving).
std::vector<LayerFigure> PlantFigures(const PlantResult& result);

/// Writes into `dir` (exists): plants.csv, plants.geojson (WGS84 when `crs` has an EPSG code,
/// or when `enu_origin` says the points are ENU metres at that WGS84 origin), plant_instances.ply
/// (the gridded points: double x y z, rgb, uchar `class` as the simulator's ids: 1 ground, 9
/// crop, 10 weed, 0 noise; int `instance` = plant id + 1, 0 for none), spray_plan.csv (time_s,
/// valve, state, along_m) and plant_summary.json (counts, rows, liquid saving, status). An
/// empty result writes the same files empty, the status in each ('#' line, fieldslam_note).
/// crs.offset is added back to every coordinate. Throws core::Error naming the file when it
/// cannot write.
LayerOutput WritePlantOutputs(const std::string& dir, const PlantResult& result,
                              const PlantOptions& options, const terrain::RasterCrs& crs,
                              const std::optional<core::Geodetic>& enu_origin = std::nullopt);

}  // namespace fieldslam::mappers::vegetation
