#include "mappers/semantic/semantic_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <unordered_set>

#include "core/atomic_file.hpp"
#include "core/strings.hpp"
#include "io/labeled_cloud_io.hpp"
#include "io/raster_io.hpp"

namespace fieldslam::mappers::semantic {
namespace {

std::uint64_t ColumnKey(double x, double y, double cell) {
  const auto ix = static_cast<std::int64_t>(std::floor(x / cell));
  const auto iy = static_cast<std::int64_t>(std::floor(y / cell));
  return (static_cast<std::uint64_t>(ix) << 32) ^ static_cast<std::uint32_t>(iy);
}

// Fuel voxels per m^2 on a north-up grid over the map's extent (x east, y north); cells
// without any mapped voxel are nodata (not seen), not zero.
io::GridRaster FuelDensity(const std::vector<Eigen::Vector3d>& all,
                           const std::vector<Eigen::Vector3d>& fuel, double cell) {
  io::GridRaster r;
  r.cell_m = cell;
  if (fuel.empty()) return r;
  double min_x = fuel.front().x(), max_x = min_x, min_y = fuel.front().y(), max_y = min_y;
  for (const auto& p : all) {
    min_x = std::min(min_x, p.x());
    max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y());
    max_y = std::max(max_y, p.y());
  }
  r.min_x = std::floor(min_x / cell) * cell - cell;
  r.max_y = std::ceil(max_y / cell) * cell + cell;
  r.cols = static_cast<int>(std::ceil((max_x - r.min_x) / cell)) + 1;
  r.rows = static_cast<int>(std::ceil((r.max_y - min_y) / cell)) + 1;
  r.values.assign(static_cast<std::size_t>(r.cols) * r.rows, r.nodata);
  const auto cell_of = [&](const Eigen::Vector3d& p) -> float* {
    const int c = static_cast<int>((p.x() - r.min_x) / cell);
    const int row = static_cast<int>((r.max_y - p.y()) / cell);
    if (c < 0 || row < 0 || c >= r.cols || row >= r.rows) return nullptr;
    return &r.values[static_cast<std::size_t>(row) * r.cols + c];
  };
  for (const auto& p : all)
    if (float* v = cell_of(p)) *v = 0.0f;
  const float per = static_cast<float>(1.0 / (cell * cell));
  for (const auto& p : fuel)
    if (float* v = cell_of(p)) *v += per;
  return r;
}

}  // namespace

std::vector<ClassStatistics> Statistics(const std::vector<SemanticVoxel>& voxels,
                                        const ClassTable& table, double voxel_m) {
  std::vector<ClassStatistics> stats(static_cast<std::size_t>(table.size()));
  std::vector<std::unordered_set<std::uint64_t>> columns(stats.size());
  for (std::size_t id = 0; id < stats.size(); ++id) stats[id].id = static_cast<int>(id);
  for (const auto& v : voxels) {
    if (v.label < 0 || v.label >= table.size()) continue;
    ++stats[static_cast<std::size_t>(v.label)].voxels;
    columns[static_cast<std::size_t>(v.label)].insert(
        ColumnKey(v.center.x(), v.center.y(), voxel_m));
  }
  for (std::size_t id = 0; id < stats.size(); ++id) {
    stats[id].area_m2 = static_cast<double>(columns[id].size()) * voxel_m * voxel_m;
    stats[id].volume_m3 = static_cast<double>(stats[id].voxels) * voxel_m * voxel_m * voxel_m;
  }
  return stats;
}

namespace {

// semantic_classes.csv, the report's rows per class and the fuel figures.
void WriteClasses(const std::filesystem::path& dir, const SemanticOptions& options,
                  const ClassTable& table, const std::vector<SemanticVoxel>& voxels,
                  const std::set<int>& fuel_ids, LayerOutput* out) {
  std::string csv = "id,name,voxels,area_m2,volume_m3\n";
  std::size_t fuel_voxels = 0;
  double fuel_area = 0.0, fuel_volume = 0.0;
  for (const auto& s : Statistics(voxels, table, options.voxel_size_m)) {
    const SemanticClass& c = table.at(s.id);
    csv += std::to_string(s.id) + "," + c.name + "," + std::to_string(s.voxels) + "," +
           core::FormatFixed(s.area_m2, 3) + "," + core::FormatFixed(s.volume_m3, 4) + "\n";
    if (fuel_ids.count(s.id)) {
      fuel_voxels += s.voxels;
      fuel_area += s.area_m2;
      fuel_volume += s.volume_m3;
    }
    if (s.voxels > 0)
      out->rows.push_back({"class " + c.name, std::to_string(s.voxels) + " voxels, " +
                                                  core::FormatFixed(s.area_m2, 2) +
                                                  " m² footprint, " +
                                                  core::FormatFixed(s.volume_m3, 3) + " m³"});
  }
  const std::string path = (dir / "semantic_classes.csv").string();
  core::WriteFileAtomically(path, csv);
  out->files.push_back(path);
  out->figures.push_back({"voxels", static_cast<double>(voxels.size()), "", "voxels"});
  out->figures.push_back({"fuel_voxels", static_cast<double>(fuel_voxels), "", "fuel voxels"});
  out->figures.push_back({"fuel_area_m2", fuel_area, "m²", "fuel footprint"});
  out->figures.push_back({"fuel_volume_m3", fuel_volume, "m³", "fuel volume"});
  out->figures.push_back({"voxel_m", options.voxel_size_m, "m", "voxel"});
}

// The fuel density grid as PNG (and GeoTIFF when georeferenced). A map too large for the cell
// (over kMaxCells) is gridded coarser, and the report says at which cell.
void WriteDensity(const std::filesystem::path& dir, const LayerContext& ctx,
                  const SemanticOptions& options, const std::vector<Eigen::Vector3d>& centers,
                  const std::vector<Eigen::Vector3d>& fuel, LayerOutput* out) {
  constexpr double kMaxCells = 4e6;
  double cell = options.density_cell_m;
  io::GridRaster density = FuelDensity(centers, fuel, cell);
  while (static_cast<double>(density.cols) * density.rows > kMaxCells) {
    cell *= 2.0;
    density = FuelDensity(centers, fuel, cell);
  }
  if (density.cols == 0) return;  // no fuel: no grid
  if (cell != options.density_cell_m)
    out->rows.push_back({"fuel density cell", core::FormatFixed(cell, 2) +
                                                  " m (density_cell_m would exceed 4 million "
                                                  "cells over this map)"});
  io::HeatmapStyle style;
  style.title = "fuel density (" + core::FormatFixed(cell, 2) + " m cells" +
                (ctx.geo_origin ? ")" : ", world frame)");
  style.unit = "fuel voxels / m²";
  style.north_arrow = ctx.geo_origin.has_value();
  const std::string png = (dir / "semantic_fuel_density.png").string();
  io::WriteHeatmapPng(png, density, style);
  out->files.push_back(png);
  if (!ctx.geo_origin) return;
  const std::string tif = (dir / "semantic_fuel_density.tif").string();
  io::WriteGeoTiff(
      tif, density, *ctx.geo_origin,
      "fuel voxels per m^2 (" + core::FormatFixed(options.voxel_size_m, 3) + " m voxels)");
  out->files.push_back(tif);
}

}  // namespace

LayerOutput WriteSemanticOutputs(const LayerContext& ctx, const SemanticOptions& options,
                                 const ClassTable& table,
                                 const std::vector<SemanticVoxel>& voxels) {
  LayerOutput out;
  const std::filesystem::path dir(ctx.out_dir);
  // Georeferenced runs write in the geo-frame (ENU at the geo origin), like the other layers.
  const bool geo = ctx.geo_origin.has_value();
  std::vector<Eigen::Vector3d> centers, fuel;
  std::vector<std::uint8_t> classes;
  std::vector<std::array<std::uint8_t, 3>> colors;
  std::set<int> fuel_ids;
  for (const auto& name : options.fuel_classes) fuel_ids.insert(*table.Find(name));
  for (const auto& v : voxels) {
    const Eigen::Vector3d c = geo ? ctx.T_geo_world * v.center : v.center;
    centers.push_back(c);
    classes.push_back(static_cast<std::uint8_t>(v.label));
    colors.push_back(table.at(v.label).color);
    if (fuel_ids.count(v.label)) fuel.push_back(c);
  }
  if (options.write_ply) {
    const std::string ply = (dir / "semantic_voxels.ply").string();
    io::WriteLabeledPly(ply, centers, classes, colors);
    out.files.push_back(ply);
  }
  WriteClasses(dir, options, table, voxels, fuel_ids, &out);
  WriteDensity(dir, ctx, options, centers, fuel, &out);
  return out;
}

}  // namespace fieldslam::mappers::semantic
