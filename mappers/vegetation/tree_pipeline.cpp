#include "mappers/vegetation/tree_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "mappers/terrain/terrain_grid.hpp"
#include "mappers/vegetation/tree_segmentation.hpp"

namespace fieldslam::mappers::vegetation {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Step 1: the non-ground points higher above the DEM than the threshold.
void SelectVegetation(const terrain::TerrainResult& t, const TreeOptions& o, TreeResult& r) {
  r.ground_rmse_m = t.mesh.rmse_m;
  const AboveGroundOptions& a = o.above_ground;
  r.threshold_m = a.fixed_m > 0.0 ? a.fixed_m : std::max(a.min_m, a.rmse_factor * t.mesh.rmse_m);
  for (std::size_t i = 0; i < t.points.size(); ++i) {
    if (t.ground[i]) continue;
    const Eigen::Vector3f& p = t.points[i];
    const float z = terrain::ValueAt(t.dem, p.x(), p.y());
    if (!std::isfinite(z)) {
      ++r.outside_dem;
      continue;
    }
    const float h = p.z() - z;
    if (h <= r.threshold_m) continue;
    r.vegetation.push_back(p);
    r.height.push_back(h);
    r.source.push_back(static_cast<std::uint32_t>(i));
  }
}

double Percentile(std::vector<double> v, double percent) {
  if (v.empty()) return kNaN;
  const auto k = static_cast<std::size_t>(
      std::clamp(std::lround(percent / 100.0 * static_cast<double>(v.size() - 1)), 0L,
                 static_cast<long>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/// Step 4: per-tree figures from the instances.
void TreeAttributes(const terrain::TerrainResult& t, const TreeOptions& o, TreeResult& r) {
  const std::size_t n = r.stems.stems.size();
  std::vector<Tree> trees(n);
  std::vector<Eigen::Vector2d> sum(n, Eigen::Vector2d::Zero());
  for (std::size_t i = 0; i < r.vegetation.size(); ++i) {
    if (r.instance[i] == 0) continue;
    const auto k = static_cast<std::size_t>(r.instance[i] - 1);
    ++trees[k].points;
    sum[k] += r.vegetation[i].head<2>().cast<double>();
    trees[k].height_m = std::max(trees[k].height_m, static_cast<double>(r.height[i]));
  }
  std::vector<std::vector<double>> crown(n);
  for (std::size_t i = 0; i < r.vegetation.size(); ++i) {
    if (r.instance[i] == 0) continue;
    const auto k = static_cast<std::size_t>(r.instance[i] - 1);
    if (r.height[i] <= o.crown.crown_min_height_fraction * trees[k].height_m ||
        r.height[i] <= o.stem.slice_max_m)
      continue;
    crown[k].push_back(
        (r.vegetation[i].head<2>().cast<double>() - r.stems.stems[k].position).norm());
  }
  std::vector<std::int32_t> renumber(n + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const Stem& s = r.stems.stems[k];
    Tree& tree = trees[k];
    if (tree.points < static_cast<std::size_t>(o.segmentation.min_tree_points)) continue;
    tree.id = static_cast<int>(r.trees.size()) + 1;
    renumber[k + 1] = tree.id;
    tree.stem = s.position;
    tree.centroid = sum[k] / static_cast<double>(tree.points);
    tree.z_base_m = terrain::ValueAt(t.dem, s.position.x(), s.position.y());
    tree.dbh_m = s.dbh_m;
    tree.dbh_rmse_m = std::isfinite(s.dbh_m) ? s.fit.rmse_m : kNaN;
    tree.dbh_arc_deg = s.fit.arc_deg;
    tree.dbh_points = s.band_points;
    tree.stem_points = s.points.size();
    tree.crown_radius_m = Percentile(crown[k], o.crown.percentile);
    r.trees.push_back(tree);
  }
  for (std::int32_t& id : r.instance) id = renumber[static_cast<std::size_t>(id)];
}

/// Step 5 over the DEM's extent; cells outside the DEM are empty.
void Density(const terrain::TerrainResult& t, const TreeOptions& o, TreeResult& r) {
  const io::GridRaster& dem = t.dem;
  std::size_t cells = 0;
  for (const float v : dem.values) cells += std::isfinite(v) ? 1 : 0;
  r.plot_area_ha = static_cast<double>(cells) * dem.cell_m * dem.cell_m / 1e4;
  const Eigen::Vector2d lo(dem.min_x, dem.max_y - dem.rows * dem.cell_m);
  const Eigen::Vector2d hi(dem.min_x + dem.cols * dem.cell_m, dem.max_y);
  const io::GridRaster grid =
      terrain::MakeGrid(lo, hi, std::min(o.density.cell_m, (hi - lo).maxCoeff()));
  std::vector<Eigen::Vector2d> centroids;
  for (const Tree& tree : r.trees) centroids.push_back(tree.centroid);
  r.density = KernelDensity(centroids, grid, o.density);
  io::GridRaster& d = r.density.raster;
  for (int row = 0; row < d.rows; ++row)
    for (int c = 0; c < d.cols; ++c) {
      const double x = d.min_x + (c + 0.5) * d.cell_m, y = d.max_y - (row + 0.5) * d.cell_m;
      if (!std::isfinite(terrain::ValueAt(dem, x, y)))
        d.values[static_cast<std::size_t>(row) * d.cols + c] = std::nanf("");
    }
}

std::string NoStemsMessage(const TreeResult& r, const TreeOptions& o) {
  std::ostringstream s;
  const StemDetection& d = r.stems;
  s << "no stems found: " << d.slice_points << " vegetation points in the stem slice "
    << o.stem.slice_min_m << "-" << o.stem.slice_max_m << " m above the DEM, " << d.clusters
    << " clusters (" << d.too_small << " under " << o.stem.min_points << " points, " << d.too_wide
    << " wider than " << o.stem.max_width_m << " m, " << d.too_short << " too short)";
  if (d.too_wide > 0 && d.clusters <= 2)
    s << "; the slice is one cluster " << d.widest_cluster_m << " m wide, not a stand of stems";
  if (d.slice_points == 0) s << "; a plot with no trees?";
  return s.str();
}

}  // namespace

const char* TreeStatusName(TreeStatus status) {
  switch (status) {
    case TreeStatus::kOk:
      return "ok";
    case TreeStatus::kNoGround:
      return "no_ground";
    case TreeStatus::kNoVegetation:
      return "no_vegetation";
    case TreeStatus::kNoStems:
      return "no_stems";
  }
  return "unknown";
}

TreeResult DetectTrees(const terrain::TerrainResult& terrain, const TreeOptions& options,
                       core::Logger& logger) {
  TreeResult r;
  auto t0 = Clock::now();
  if (terrain.ground_points == 0 || terrain::FiniteCells(terrain.dem) == 0) {
    r.status = TreeStatus::kNoGround;
    r.message =
        "no ground found: the terrain layer classified no point as ground, so there is "
        "no DEM to measure heights from (is the floor cut from the cloud?)";
    logger.Warn("vegetation: " + r.message);
    return r;
  }
  SelectVegetation(terrain, options, r);
  r.timings.normalize_s = Since(t0);
  if (r.vegetation.empty()) {
    r.status = TreeStatus::kNoVegetation;
    std::ostringstream s;
    s << "no vegetation: no point is more than " << r.threshold_m
      << " m above the DEM (a plot with no trees)";
    r.message = s.str();
    logger.Warn("vegetation: " + r.message);
  } else {
    t0 = Clock::now();
    r.stems = DetectStems(r.vegetation, r.height, options);
    r.timings.stems_s = Since(t0);
    t0 = Clock::now();
    r.instance = GrowTrees(r.vegetation, r.stems.stems, options.segmentation);
    r.timings.grow_s = Since(t0);
    t0 = Clock::now();
    TreeAttributes(terrain, options, r);
    r.timings.attributes_s = Since(t0);
    if (r.trees.empty()) {
      r.status = TreeStatus::kNoStems;
      r.message = NoStemsMessage(r, options);
      logger.Warn("vegetation: " + r.message);
    }
  }
  if (r.instance.size() != r.vegetation.size()) r.instance.assign(r.vegetation.size(), 0);
  t0 = Clock::now();
  Density(terrain, options, r);
  r.timings.density_s = Since(t0);
  return r;
}

}  // namespace fieldslam::mappers::vegetation
