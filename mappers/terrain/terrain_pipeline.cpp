#include "mappers/terrain/terrain_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "mappers/terrain/label_vote.hpp"
#include "mappers/terrain/terrain_grid.hpp"
#include "mappers/terrain/traversability.hpp"

namespace fieldslam::mappers::terrain {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Drops non-finite points (warned about); throws kInput when none is left.
std::size_t DropNonFinite(std::vector<Eigen::Vector3f>& points, core::Logger& logger) {
  const std::size_t before = points.size();
  points.erase(std::remove_if(points.begin(), points.end(),
                              [](const Eigen::Vector3f& p) { return !p.allFinite(); }),
               points.end());
  const std::size_t dropped = before - points.size();
  if (dropped > 0)
    logger.Warn("terrain: dropped " + std::to_string(dropped) + " points with NaN/inf coordinates");
  if (points.empty()) {
    core::ErrorLocation at;
    throw core::Error(core::ErrorKind::kInput, at,
                      "no finite points: the terrain layer needs a non-empty cloud");
  }
  return dropped;
}

/// An empty grid of `cell_m` over the points' x-y box, checked.
io::GridRaster GridOver(const std::vector<Eigen::Vector3f>& points, double cell_m, const char* name,
                        core::Logger& logger) {
  if (!(cell_m > 0.0) || !std::isfinite(cell_m))
    core::ThrowInvalidArgument(std::string("terrain: ") + name + " must be > 0 m");
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector2d hi = -lo;
  for (const auto& p : points) {
    lo = lo.cwiseMin(p.head<2>().cast<double>());
    hi = hi.cwiseMax(p.head<2>().cast<double>());
  }
  const Eigen::Vector2d extent = hi - lo;
  if (extent.x() / cell_m * (extent.y() / cell_m) > 4e8) {
    std::ostringstream s;
    s << "terrain: " << name << " " << cell_m << " m over " << extent.x() << " x " << extent.y()
      << " m is more than 400 million cells";
    core::ThrowInvalidArgument(s.str());
  }
  if (cell_m > extent.maxCoeff()) {
    std::ostringstream s;
    s << "terrain: " << name << " " << cell_m << " m is larger than the cloud (" << extent.x()
      << " x " << extent.y() << " m): one cell";
    logger.Warn(s.str());
  }
  return MakeGrid(lo, hi, cell_m);
}

void ComputeRasters(TerrainResult& r, const TerrainOptions& o, core::Logger& logger) {
  const io::GridRaster grid = GridOver(r.points, o.grid.gsd_m, "grid.gsd_m", logger);
  const int fill_cells = static_cast<int>(std::floor(o.grid.fill_max_distance_m / o.grid.gsd_m));
  r.dem = CellMean(r.points, r.ground, grid);
  r.dem_filled = FillHoles(r.dem, fill_cells);
  r.dsm = CellMax(r.points, {}, grid);
  r.dsm_filled = FillHoles(r.dsm, fill_cells);
  r.slope_deg = SlopeDegrees(r.dem);
  r.roughness_m =
      FitLocalPlanes(r.points, r.ground, grid, o.grid.roughness_window_cells, 3).roughness_m;
}

void ComputeTraversability(TerrainResult& r, const TerrainOptions& o, core::Logger& logger) {
  const TraversabilityOptions& t = o.traversability;
  const FuzzyTraversability fuzzy(t);
  r.heuristic = HeuristicTraversability(
      r.points, r.ground, r.dem,
      GridOver(r.points, t.heuristic_cell_m, "traversability.heuristic_cell_m", logger),
      t.heuristic_max_ratio, t.obstacle_max_height_m);
  const io::GridRaster grid =
      GridOver(r.points, t.fuzzy_cell_m, "traversability.fuzzy_cell_m", logger);
  const std::vector<std::uint8_t> surface =
      SurfacePoints(r.points, r.ground, r.dem, t.obstacle_max_height_m);
  const PlaneFitRasters fit =
      FitLocalPlanes(r.points, surface, grid, t.fuzzy_window_cells, t.fuzzy_min_points);
  r.fuzzy = grid;
  r.fuzzy_cost = grid;
  for (std::size_t c = 0; c < grid.values.size(); ++c) {
    const float rough = fit.roughness_m.values[c], slope = fit.slope_deg.values[c];
    if (!std::isfinite(rough) || !std::isfinite(slope)) continue;
    const double v = fuzzy.Evaluate(rough, slope);
    r.fuzzy.values[c] = static_cast<float>(v);
    r.fuzzy_cost.values[c] = static_cast<float>(1.0 - v);
  }
}

}  // namespace

TerrainResult ComputeTerrain(std::vector<Eigen::Vector3f> points, const TerrainOptions& options,
                             core::Logger& logger) {
  TerrainResult r;
  r.dropped_non_finite = DropNonFinite(points, logger);
  r.input_points = points.size();
  auto t0 = Clock::now();
  const SorResult sor = StatisticalOutlierRemoval(points, options.sor);
  r.outliers = sor.outliers;
  r.points.reserve(points.size() - sor.outliers);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (sor.keep[i]) r.points.push_back(points[i]);
  r.timings.sor_s = Since(t0);

  t0 = Clock::now();
  CsfResult csf = ClothSimulationFilter(r.points, options.csf);
  r.ground = std::move(csf.ground);
  r.ground_points = csf.ground_points;
  r.csf_iterations = csf.iterations;
  r.csf_converged = csf.converged;
  r.cloth = std::move(csf.cloth);
  r.timings.csf_s = Since(t0);
  if (r.ground_points == 0) logger.Warn("terrain: no ground points; the DEM is empty");

  t0 = Clock::now();
  ComputeRasters(r, options, logger);
  if (options.csf.dem_refine && r.ground_points > 0) {
    r.ground_points = 0;
    for (std::size_t i = 0; i < r.points.size(); ++i) {
      const float z = ValueAt(r.dem, r.points[i].x(), r.points[i].y());
      r.ground[i] = std::isfinite(z) && std::abs(r.points[i].z() - z) < options.csf.class_threshold;
      r.ground_points += r.ground[i];
    }
    ComputeRasters(r, options, logger);
  }
  if (options.vote.radius_m > 0.0 && !r.points.empty()) {
    const VoteResult vote = VoteClasses(r.points, r.ground, options.vote);
    r.voted_to_non_ground = vote.to_non_ground;
    r.voted_to_ground = vote.to_ground;
    r.ground_points = 0;
    for (const std::uint8_t g : r.ground) r.ground_points += g;
    ComputeRasters(r, options, logger);
  }
  r.timings.rasters_s = Since(t0);
  t0 = Clock::now();
  r.mesh = BuildGroundMesh(r.points, r.ground, options.grid.mesh_cell_m);
  if (r.ground_points > 0 && r.mesh.triangles.empty())
    logger.Warn("terrain: the ground points are collinear or too few for a mesh");
  r.timings.mesh_s = Since(t0);
  t0 = Clock::now();
  ComputeTraversability(r, options, logger);
  r.timings.traversability_s = Since(t0);
  return r;
}

}  // namespace fieldslam::mappers::terrain
