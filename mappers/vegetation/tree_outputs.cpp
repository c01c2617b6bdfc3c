#include "mappers/vegetation/tree_outputs.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "core/atomic_file.hpp"
#include "io/raster_io.hpp"
#include "mappers/vegetation/vegetation_geojson.hpp"

namespace fieldslam::mappers::vegetation {
namespace {

std::string Num(double v, int digits) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

void WriteCsv(const std::string& path, const TreeResult& r, const terrain::RasterCrs& crs) {
  std::ostringstream s;
  s << "id,x_m,y_m,z_base_m,dbh_m,height_m,crown_radius_m,centroid_x_m,centroid_y_m,points,"
       "stem_points,dbh_points,dbh_rmse_m,dbh_arc_deg\n";
  const Eigen::Vector3d& o = crs.offset;
  for (const Tree& t : r.trees)
    s << t.id << ',' << Num(t.stem.x() + o.x(), 3) << ',' << Num(t.stem.y() + o.y(), 3) << ','
      << Num(t.z_base_m + o.z(), 3) << ',' << Num(t.dbh_m, 4) << ',' << Num(t.height_m, 3) << ','
      << Num(t.crown_radius_m, 3) << ',' << Num(t.centroid.x() + o.x(), 3) << ','
      << Num(t.centroid.y() + o.y(), 3) << ',' << t.points << ',' << t.stem_points << ','
      << t.dbh_points << ',' << Num(t.dbh_rmse_m, 4) << ',' << Num(t.dbh_arc_deg, 1) << '\n';
  core::WriteFileAtomically(path, s.str());
}

void WriteGeoJson(const std::string& path, const TreeResult& r, const terrain::RasterCrs& crs) {
  std::vector<GeoPoint> points;
  for (const Tree& t : r.trees) {
    GeoPoint p;
    p.position = Eigen::Vector3d(t.stem.x(), t.stem.y(), t.z_base_m) + crs.offset;
    p.numbers = {{"id", t.id},
                 {"dbh_m", t.dbh_m},
                 {"height_m", t.height_m},
                 {"crown_radius_m", t.crown_radius_m},
                 {"points", static_cast<double>(t.points)}};
    p.texts = {{"kind", "tree"}};
    points.push_back(std::move(p));
  }
  WritePointsGeoJson(path, points, crs, r.message);
}

std::array<std::uint8_t, 3> InstanceColor(std::int32_t id) {
  // Golden-ratio hues, full saturation.
  const double h = std::fmod(0.618034 * id, 1.0) * 6.0;
  const double f = h - std::floor(h);
  const auto c = [](double v) { return static_cast<std::uint8_t>(40 + 215 * v); };
  switch (static_cast<int>(h)) {
    case 0:
      return {c(1), c(f), c(0)};
    case 1:
      return {c(1 - f), c(1), c(0)};
    case 2:
      return {c(0), c(1), c(f)};
    case 3:
      return {c(0), c(1 - f), c(1)};
    case 4:
      return {c(f), c(0), c(1)};
    default:
      return {c(1), c(0), c(1 - f)};
  }
}

template <class T>
void Put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

void WriteInstancePly(const std::string& path, const TreeResult& r, const terrain::TerrainResult& t,
                      const terrain::RasterCrs& crs) {
  std::vector<std::uint8_t> cls(t.points.size(), 1);
  std::vector<std::int32_t> inst(t.points.size(), 0);
  for (std::size_t i = 0; i < t.points.size(); ++i)
    if (t.ground[i]) cls[i] = 2;
  for (std::size_t k = 0; k < r.source.size(); ++k) {
    cls[r.source[k]] = r.instance[k] > 0 ? 5 : 4;
    inst[r.source[k]] = r.instance[k];
  }
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\ncomment fieldslam vegetation instances, frame "
    << crs.name << "\nelement vertex " << t.points.size()
    << "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\n"
       "property uchar green\nproperty uchar blue\nproperty uchar class\nproperty int instance\n"
       "end_header\n";
  std::string out = h.str();
  out.reserve(out.size() + t.points.size() * 32);
  for (std::size_t i = 0; i < t.points.size(); ++i) {
    const Eigen::Vector3d p = t.points[i].cast<double>() + crs.offset;
    Put(out, p.x());
    Put(out, p.y());
    Put(out, p.z());
    const std::array<std::uint8_t, 3> rgb = inst[i] > 0 ? InstanceColor(inst[i])
                                            : cls[i] == 2
                                                ? std::array<std::uint8_t, 3>{160, 110, 60}
                                                : std::array<std::uint8_t, 3>{150, 150, 150};
    for (const std::uint8_t c : rgb) Put(out, c);
    Put(out, cls[i]);
    Put(out, inst[i]);
  }
  core::WriteFileAtomically(path, out);
}

}  // namespace

std::vector<LayerFigure> TreeFigures(const TreeResult& r) {
  double dbh_sum = 0.0;
  std::size_t with_dbh = 0;
  for (const Tree& t : r.trees)
    if (std::isfinite(t.dbh_m)) {
      dbh_sum += t.dbh_m;
      ++with_dbh;
    }
  const TreeTimings& t = r.timings;
  const double n = static_cast<double>(r.trees.size());
  return {
      {"trees", n, "", "trees"},
      {"trees_with_dbh", static_cast<double>(with_dbh), "", "trees with a DBH"},
      {"mean_dbh_m", with_dbh > 0 ? dbh_sum / static_cast<double>(with_dbh) : 0.0, "m", "mean DBH"},
      {"plot_area_ha", r.plot_area_ha, "ha", "plot area (DEM cells)"},
      {"trees_per_ha", r.plot_area_ha > 0 ? n / r.plot_area_ha : 0.0, "1/ha",
       "mean density (trees / plot area)"},
      {"bandwidth_x_m", r.density.bandwidth_x_m, "m", "density kernel bandwidth x"},
      {"bandwidth_y_m", r.density.bandwidth_y_m, "m", "density kernel bandwidth y"},
      {"threshold_m", r.threshold_m, "m", "above-ground threshold"},
      {"ground_rmse_m", r.ground_rmse_m, "m", "ground fit RMSE"},
      {"vegetation_points", static_cast<double>(r.vegetation.size()), "", "vegetation points"},
      {"stem_clusters", static_cast<double>(r.stems.clusters), "", "clusters in the stem slice"},
      {"stems", static_cast<double>(r.stems.stems.size()), "", "stems"},
      {"tree_time_s", t.normalize_s + t.stems_s + t.grow_s + t.attributes_s + t.density_s, "s",
       "tree stage time"},
      {"stems_time_s", t.stems_s, "s", "stem detection and DBH time"},
      {"grow_time_s", t.grow_s, "s", "region growing time"},
  };
}

LayerOutput WriteTreeOutputs(const std::string& dir, const TreeResult& r,
                             const terrain::TerrainResult& terrain, const terrain::RasterCrs& crs) {
  LayerOutput out;
  out.mapper = "vegetation.trees";
  const std::filesystem::path d(dir);
  const auto file = [&](const char* name) {
    out.files.push_back((d / name).string());
    return out.files.back();
  };
  WriteCsv(file("trees.csv"), r, crs);
  WriteGeoJson(file("trees.geojson"), r, crs);
  if (r.density.raster.cols > 0) {
    terrain::WriteTerrainGeoTiff(file("trees_density.tif"), r.density.raster, crs,
                                 "tree density (Gaussian KDE of planar centroids), trees/ha", false,
                                 {{"FIELDSLAM_BANDWIDTH_X_M", Num(r.density.bandwidth_x_m, 3)},
                                  {"FIELDSLAM_BANDWIDTH_Y_M", Num(r.density.bandwidth_y_m, 3)}});
    io::HeatmapStyle style;
    std::ostringstream title;
    title << "tree density, " << r.trees.size() << " trees (KDE, bandwidth "
          << Num(r.density.bandwidth_x_m, 1) << " x " << Num(r.density.bandwidth_y_m, 1) << " m)";
    style.title = r.trees.empty() ? "tree density: no trees" : title.str();
    style.unit = "trees/ha";
    style.min = 0.0;
    float hi = 0.0f;
    for (const float v : r.density.raster.values)
      if (std::isfinite(v)) hi = std::max(hi, v);
    style.max = hi > 0.0f ? static_cast<double>(hi) : 1.0;
    io::WriteHeatmapPng(file("trees_density.png"), r.density.raster, style);
  }
  WriteInstancePly(file("vegetation_instances.ply"), r, terrain, crs);
  out.figures = TreeFigures(r);
  out.rows.emplace_back("status", TreeStatusName(r.status));
  if (!r.message.empty()) out.rows.emplace_back("message", r.message);
  out.rows.emplace_back("CRS", crs.name);
  return out;
}

}  // namespace fieldslam::mappers::vegetation
