// WritePlantOutputs: the plant stage's files (plant_pipeline.hpp).
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.hpp"
#include "mappers/vegetation/plant_pipeline.hpp"
#include "mappers/vegetation/vegetation_geojson.hpp"

namespace fieldslam::mappers::vegetation {

namespace {

std::string Num(double v, int decimals) {
  if (!std::isfinite(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof(b), "%.*f", decimals, v);
  return b;
}

template <class T>
void Put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

void WritePlantsCsv(const std::string& path, const PlantResult& r, const Eigen::Vector3d& o) {
  std::string s = r.status.empty() ? "" : "# fieldslam: " + r.status + "\n";
  s += "id,type,row,x_m,y_m,z_m,height_m,width_m,points,row_distance_m,target_x_m,target_y_m\n";
  for (const Plant& p : r.plants) {
    const Eigen::Vector3d c = p.centroid + o;
    s += std::to_string(p.id) + "," + (p.crop ? "crop" : "weed") + "," + std::to_string(p.row) +
         "," + Num(c.x(), 4) + "," + Num(c.y(), 4) + "," + Num(c.z(), 4) + "," +
         Num(p.height_m, 4) + "," + Num(p.width_m, 4) + "," + std::to_string(p.points) + "," +
         Num(p.row_distance_m, 4) + "," + Num(p.spray_target.x() + o.x(), 4) + "," +
         Num(p.spray_target.y() + o.y(), 4) + "\n";
  }
  core::WriteFileAtomically(path, s);
}

void WriteSprayCsv(const std::string& path, const PlantResult& r, const Eigen::Vector3d& o,
                   double direction_deg) {
  std::string s = r.status.empty() ? "" : "# fieldslam: " + r.status + "\n";
  // along_m in the output frame: the offset's along-row component added back.
  const double along0 = AlongAcross(o.head<2>(), direction_deg).x();
  s += "time_s,valve,state,along_m\n";
  for (const SprayEvent& e : r.spray.events) {
    s += Num(e.time_s, 4) + "," + std::to_string(e.valve) + "," + (e.on ? "on" : "off") + "," +
         Num(e.along_m + along0, 4) + "\n";
  }
  core::WriteFileAtomically(path, s);
}

std::array<std::uint8_t, 3> ColorOf(int label, bool crop) {
  if (label == kPlantGround) return {160, 110, 60};
  if (label < 0) return {150, 150, 150};
  return crop ? std::array<std::uint8_t, 3>{40, 200, 60} : std::array<std::uint8_t, 3>{230, 60, 40};
}

void WriteInstancePly(const std::string& path, const PlantResult& r,
                      const terrain::RasterCrs& crs) {
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\ncomment fieldslam plant instances, frame " << crs.name
    << "\n";
  if (!r.status.empty()) h << "comment " << r.status << "\n";
  h << "element vertex " << r.points.size()
    << "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\n"
       "property uchar green\nproperty uchar blue\nproperty uchar class\nproperty int instance\n"
       "end_header\n";
  std::string out = h.str();
  out.reserve(out.size() + r.points.size() * 32);
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const Eigen::Vector3d p = r.points[i].cast<double>() + crs.offset;
    const int label = r.labels[i];
    const bool crop = label >= 0 && r.plants[static_cast<std::size_t>(label)].crop;
    Put(out, p.x());
    Put(out, p.y());
    Put(out, p.z());
    for (const std::uint8_t c : ColorOf(label, crop)) Put(out, c);
    const std::uint8_t cls = label == kPlantGround ? 1 : label < 0 ? 0 : crop ? 9 : 10;
    Put(out, cls);
    Put(out, static_cast<std::int32_t>(label >= 0 ? label + 1 : 0));
  }
  core::WriteFileAtomically(path, out);
}

// Plant features; positions in UTM when the points are ENU at a known WGS84 origin.
void WriteGeoJson(const std::string& path, const PlantResult& r, const terrain::RasterCrs& crs,
                  const std::optional<core::Geodetic>& enu_origin) {
  terrain::RasterCrs out_crs = crs;
  std::optional<core::LocalEnuFrame> enu;
  int zone = 0;
  if (crs.epsg == 0 && enu_origin) {
    enu.emplace(*enu_origin);
    const core::UtmPosition u = core::ToUtm(*enu_origin);
    zone = u.zone;
    out_crs = terrain::UtmCrs(u.zone, u.northern);
    out_crs.offset = Eigen::Vector3d::Zero();
  }
  std::vector<GeoPoint> points;
  for (const Plant& p : r.plants) {
    GeoPoint g;
    g.position = p.centroid + crs.offset;
    if (enu) {
      const core::UtmPosition u = core::ToUtm(enu->ToGeodetic(g.position));
      if (u.zone == zone) g.position = Eigen::Vector3d(u.easting_m, u.northing_m, u.altitude_m);
    }
    g.numbers = {
        {"id", p.id},           {"row", p.row},       {"height_m", p.height_m},
        {"width_m", p.width_m}, {"points", p.points}, {"row_distance_m", p.row_distance_m}};
    g.texts = {{"type", p.crop ? "crop" : "weed"}};
    points.push_back(std::move(g));
  }
  WritePointsGeoJson(path, points, out_crs, r.status);
}

nlohmann::json SummaryJson(const PlantResult& r, const PlantOptions& o) {
  nlohmann::json rows = nlohmann::json::array();
  for (const PlantRow& row : r.rows) {
    rows.push_back({{"offset_m", row.offset_m},
                    {"start_m", row.start_m},
                    {"end_m", row.end_m},
                    {"crops", row.crops},
                    {"estimated", row.estimated}});
  }
  const auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  return {{"status", r.status.empty() ? "ok" : r.status},
          {"plants", r.plants.size()},
          {"crops", r.crops},
          {"weeds", r.weeds},
          {"input_points", r.input_points},
          {"gridded_points", r.points.size()},
          {"ground_points", r.ground_points},
          {"noise_points", r.noise_points},
          {"wide_clusters", r.wide_clusters},
          {"has_ground", r.has_ground},
          {"ground_plane", r.has_ground ? nlohmann::json({r.ground_plane.x(), r.ground_plane.y(),
                                                          r.ground_plane.z(), r.ground_plane.w()})
                                        : nlohmann::json()},
          {"rows", rows},
          {"spray",
           {{"target", o.spray.target},
            {"footprint_m", o.spray.footprint_m},
            {"speed_mps", o.spray.speed_mps},
            {"events", r.spray.events.size()},
            {"sprayed_length_m", r.spray.sprayed_length_m},
            {"continuous_length_m", r.spray.continuous_length_m},
            {"liquid_saving_percent", finite(r.spray.liquid_saving_percent)}}},
          {"seconds", r.seconds}};
}

}  // namespace

LayerOutput WritePlantOutputs(const std::string& dir, const PlantResult& result,
                              const PlantOptions& options, const terrain::RasterCrs& crs,
                              const std::optional<core::Geodetic>& enu_origin) {
  LayerOutput out;
  out.mapper = "plants";
  const auto file = [&](const char* name) {
    out.files.push_back((std::filesystem::path(dir) / name).string());
    return out.files.back();
  };
  WritePlantsCsv(file("plants.csv"), result, crs.offset);
  WriteGeoJson(file("plants.geojson"), result, crs, enu_origin);
  WriteInstancePly(file("plant_instances.ply"), result, crs);
  WriteSprayCsv(file("spray_plan.csv"), result, crs.offset, options.rows.direction_deg);
  core::WriteFileAtomically(file("plant_summary.json"),
                            SummaryJson(result, options).dump(2) + "\n");
  out.figures = PlantFigures(result);
  if (!result.status.empty()) out.rows.emplace_back("plants", result.status);
  return out;
}

}  // namespace fieldslam::mappers::vegetation
