#include "mappers/terrain/terrain_outputs.hpp"

#include <array>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "io/labeled_cloud_io.hpp"
#include "mappers/terrain/terrain_grid.hpp"

namespace fieldslam::mappers::terrain {
namespace {

io::GridRaster MaskRaster(const io::GridRaster& like, const std::vector<std::uint8_t>& mask) {
  io::GridRaster r = like;
  for (std::size_t i = 0; i < r.values.size(); ++i) r.values[i] = mask[i] ? 1.0f : 0.0f;
  return r;
}

double FractionAtLeast(const io::GridRaster& r, float threshold) {
  std::size_t n = 0, hit = 0;
  for (const float v : r.values) {
    if (!std::isfinite(v)) continue;
    ++n;
    hit += v >= threshold ? 1 : 0;
  }
  return n > 0 ? static_cast<double>(hit) / static_cast<double>(n) : 0.0;
}

/// One raster: GeoTIFF plus PNG.
struct RasterFile {
  std::string stem;
  const io::GridRaster* raster;
  std::string description;
  bool heights;
  io::HeatmapStyle style;
};

void WriteClassifiedPly(const std::string& path, const TerrainResult& r, const RasterCrs& crs) {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::uint8_t> classes;
  std::vector<std::array<std::uint8_t, 3>> colors;
  points.reserve(r.points.size());
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    points.push_back(r.points[i].cast<double>() + crs.offset);
    classes.push_back(r.ground[i] ? 2 : 1);  // ASPRS LAS: 2 ground, 1 unclassified
    colors.push_back(r.ground[i] ? std::array<std::uint8_t, 3>{160, 110, 60}
                                 : std::array<std::uint8_t, 3>{40, 160, 40});
  }
  io::WriteLabeledPly(path, points, classes, colors);
}

void WriteSummary(const std::string& path, const TerrainResult& r, const RasterCrs& crs) {
  nlohmann::json j;
  for (const LayerFigure& f : TerrainFigures(r))
    j["figures"][f.key] = {{"value", f.value}, {"unit", f.unit}, {"label", f.label}};
  j["crs"] = {{"name", crs.name},
              {"epsg", crs.epsg},
              {"offset", {crs.offset.x(), crs.offset.y(), crs.offset.z()}}};
  j["csf_converged"] = r.csf_converged;
  core::WriteFileAtomically(path, j.dump(2) + "\n");
}

}  // namespace

std::vector<LayerFigure> TerrainFigures(const TerrainResult& r) {
  const double w = r.dem.cols * r.dem.cell_m, h = r.dem.rows * r.dem.cell_m;
  std::size_t filled = 0;
  for (const std::uint8_t m : r.dem_filled) filled += m;
  const double cells = static_cast<double>(std::max<std::size_t>(1, FiniteCells(r.dem)));
  const TerrainTimings& t = r.timings;
  return {
      {"points", static_cast<double>(r.points.size()), "", "points after outlier removal"},
      {"outliers", static_cast<double>(r.outliers), "", "outliers removed"},
      {"ground_fraction", r.GroundFraction(), "", "ground fraction"},
      {"ground_points", static_cast<double>(r.ground_points), "", "ground points"},
      {"csf_iterations", static_cast<double>(r.csf_iterations), "", "cloth steps"},
      {"dem_width_m", w, "m", "DEM extent east-west"},
      {"dem_height_m", h, "m", "DEM extent north-south"},
      {"dem_cells", static_cast<double>(FiniteCells(r.dem)), "", "DEM cells with a height"},
      {"dem_filled_fraction", static_cast<double>(filled) / cells, "", "DEM cells interpolated"},
      {"mesh_triangles", static_cast<double>(r.mesh.triangles.size()), "", "mesh triangles"},
      {"mesh_mae_m", r.mesh.mae_m, "m", "ground points to mesh MAE"},
      {"mesh_rmse_m", r.mesh.rmse_m, "m", "ground points to mesh RMSE"},
      {"heuristic_traversable", FractionAtLeast(r.heuristic, 0.5f), "",
       "heuristic: traversable fraction of cells"},
      {"fuzzy_mean", FractionAtLeast(r.fuzzy, 0.5f), "",
       "fuzzy: fraction of cells with traversability >= 0.5"},
      {"time_s", t.sor_s + t.csf_s + t.rasters_s + t.mesh_s + t.traversability_s, "s",
       "computation time"},
      {"csf_time_s", t.csf_s, "s", "cloth simulation time"},
      {"sor_time_s", t.sor_s, "s", "outlier removal time"},
      {"rasters_time_s", t.rasters_s, "s", "DEM/DSM/slope/roughness time"},
      {"mesh_time_s", t.mesh_s, "s", "ground mesh time"},
      {"traversability_time_s", t.traversability_s, "s", "traversability time"},
  };
}

namespace {

io::HeatmapStyle Style(std::string title, std::string unit, double lo, double hi) {
  io::HeatmapStyle s;
  s.title = std::move(title);
  s.unit = std::move(unit);
  s.min = lo;
  s.max = hi;
  return s;
}

/// The rasters: GeoTIFF each, PNG for those with a style, the two hillshades.
void WriteRasters(const TerrainResult& r, const RasterCrs& crs, const std::filesystem::path& d,
                  std::vector<std::string>& files_out) {
  const io::GridRaster dem_mask = MaskRaster(r.dem, r.dem_filled);
  const io::GridRaster dsm_mask = MaskRaster(r.dsm, r.dsm_filled);
  const std::vector<RasterFile> files = {
      {"terrain_dem", &r.dem, "DEM: mean ground height, m", true, {}},
      {"terrain_dsm", &r.dsm, "DSM: highest point, m", true, {}},
      {"terrain_dem_filled", &dem_mask, "1: DEM cell interpolated", false, {}},
      {"terrain_dsm_filled", &dsm_mask, "1: DSM cell interpolated", false, {}},
      {"terrain_slope", &r.slope_deg, "slope of the DEM, deg", false,
       Style("slope", "deg", 0.0, 45.0)},
      {"terrain_roughness", &r.roughness_m, "roughness: std of residuals to a local plane, m",
       false, Style("roughness", "m", 0.0, 0.2)},
      {"terrain_trav_heuristic", &r.heuristic, "heuristic traversability (1 traversable)", false,
       Style("traversability (heuristic)", "", 0.0, 1.0)},
      {"terrain_trav_fuzzy", &r.fuzzy, "fuzzy traversability in [0, 1]", false,
       Style("traversability (fuzzy)", "", 0.0, 1.0)},
      {"terrain_cost_fuzzy", &r.fuzzy_cost, "fuzzy cost = 1 - traversability", false, {}},
  };
  for (const RasterFile& f : files) {
    const std::string tif = (d / (f.stem + ".tif")).string();
    WriteTerrainGeoTiff(tif, *f.raster, crs, f.description, f.heights);
    files_out.push_back(tif);
    if (f.style.title.empty()) continue;
    const std::string png = (d / (f.stem + ".png")).string();
    io::WriteHeatmapPng(png, *f.raster, f.style);
    files_out.push_back(png);
  }
  const std::string dem_png = (d / "terrain_dem_hillshade.png").string();
  io::WriteHeatmapPng(dem_png, Hillshade(r.dem), Style("DEM hillshade", "", 0.0, 1.0));
  const std::string dsm_png = (d / "terrain_dsm_hillshade.png").string();
  io::WriteHeatmapPng(dsm_png, Hillshade(r.dsm), Style("DSM hillshade", "", 0.0, 1.0));
  files_out.insert(files_out.end(), {dem_png, dsm_png});
}

}  // namespace

LayerOutput WriteTerrainOutputs(const TerrainResult& r, const TerrainOptions& options,
                                const RasterCrs& crs, const std::string& dir) {
  LayerOutput out;
  out.mapper = "terrain";
  const std::filesystem::path d(dir);
  WriteRasters(r, crs, d, out.files);
  if (options.write_ply) {
    WriteClassifiedPly((d / "terrain_classified.ply").string(), r, crs);
    out.files.push_back((d / "terrain_classified.ply").string());
  }
  if (options.write_mesh) {
    GroundMesh mesh = r.mesh;
    for (auto& v : mesh.vertices) v += crs.offset;
    WriteMeshPly((d / "terrain_mesh.ply").string(), mesh);
    out.files.push_back((d / "terrain_mesh.ply").string());
  }
  WriteSummary((d / "terrain_summary.json").string(), r, crs);
  out.files.push_back((d / "terrain_summary.json").string());
  out.figures = TerrainFigures(r);
  out.rows.emplace_back("CRS", crs.name);
  return out;
}

}  // namespace fieldslam::mappers::terrain
