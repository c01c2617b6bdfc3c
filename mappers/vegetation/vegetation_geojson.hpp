#pragma once
/// Point features as GeoJSON (RFC 7946): longitude, latitude (WGS84) and height when the
/// coordinates are in a projected CRS with an EPSG code (GDAL/PROJ transform them), else the
/// local frame's metres with a top-level "crs" member naming the frame (not WGS84: a GIS shows
/// them, but not on a world map). Used for trees and plants.

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "mappers/terrain/terrain_geotiff.hpp"

namespace fieldslam::mappers::vegetation {

/// One point feature.
struct GeoPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< In the CRS (offset added), m.
  std::vector<std::pair<std::string, double>> numbers;     ///< Numeric properties (NaN -> null).
  std::vector<std::pair<std::string, std::string>> texts;  ///< Text properties.
};

/// Writes `points` to `path` atomically (an empty FeatureCollection for none); `note` goes into
/// the collection's "fieldslam_note" member when not empty. Throws core::Error naming `path`
/// (kInvalidArgument for an unknown EPSG code, kIo when it cannot write).
void WritePointsGeoJson(const std::string& path, const std::vector<GeoPoint>& points,
                        const terrain::RasterCrs& crs, const std::string& note = "");

}  // namespace fieldslam::mappers::vegetation
