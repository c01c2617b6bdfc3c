#include "mappers/vegetation/vegetation_geojson.hpp"

#include <ogr_spatialref.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace fieldslam::mappers::vegetation {
namespace {

struct TransformDeleter {
  void operator()(OGRCoordinateTransformation* t) const {
    OGRCoordinateTransformation::DestroyCT(t);
  }
};
using Transform = std::unique_ptr<OGRCoordinateTransformation, TransformDeleter>;

Transform ToWgs84(const std::string& path, int epsg) {
  OGRSpatialReference src, dst;
  if (src.importFromEPSG(epsg) != OGRERR_NONE) {
    core::ErrorLocation at;
    at.file = path;
    throw core::Error(core::ErrorKind::kInvalidArgument, at,
                      "unknown EPSG code " + std::to_string(epsg));
  }
  dst.importFromEPSG(4326);
  src.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  dst.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  Transform t(OGRCreateCoordinateTransformation(&src, &dst));
  if (!t) {
    core::ErrorLocation at;
    at.file = path;
    throw core::Error(core::ErrorKind::kIo, at,
                      "cannot transform EPSG:" + std::to_string(epsg) + " to WGS84");
  }
  return t;
}

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace

void WritePointsGeoJson(const std::string& path, const std::vector<GeoPoint>& points,
                        const terrain::RasterCrs& crs, const std::string& note) {
  Transform wgs84 = crs.epsg > 0 ? ToWgs84(path, crs.epsg) : nullptr;
  nlohmann::json features = nlohmann::json::array();
  for (const GeoPoint& p : points) {
    double x = p.position.x(), y = p.position.y(), z = p.position.z();
    if (wgs84 && !wgs84->Transform(1, &x, &y, &z)) {
      core::ErrorLocation at;
      at.file = path;
      throw core::Error(core::ErrorKind::kIo, at, "a point does not transform to WGS84");
    }
    nlohmann::json props = nlohmann::json::object();
    for (const auto& [k, v] : p.numbers) props[k] = Number(v);
    for (const auto& [k, v] : p.texts) props[k] = v;
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "Point"}, {"coordinates", {x, y, z}}}},
                        {"properties", props}});
  }
  nlohmann::json j = {{"type", "FeatureCollection"}, {"features", features}};
  if (!wgs84) j["crs"] = {{"type", "name"}, {"properties", {{"name", crs.name}, {"units", "m"}}}};
  if (!note.empty()) j["fieldslam_note"] = note;
  core::WriteFileAtomically(path, j.dump(1) + "\n");
}

}  // namespace fieldslam::mappers::vegetation
