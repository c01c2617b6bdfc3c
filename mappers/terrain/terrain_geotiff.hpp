#pragma once
/// GeoTIFF output of the terrain rasters through GDAL with a chosen CRS: UTM (EPSG 326zz /
/// 327zz) when the points were georeferenced, a projected CRS by EPSG code when the cloud
/// already is in one, or a local engineering frame (LOCAL_CS named after the frame, the
/// name repeated in the FIELDSLAM_FRAME metadata item) otherwise. Nodata is set on the band.

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "io/raster_io.hpp"

namespace fieldslam::mappers::terrain {

/// The frame the rasters' coordinates are in.
struct RasterCrs {
  int epsg = 0;      ///< EPSG code of a projected CRS; 0: a local frame.
  std::string name;  ///< Human name ("WGS 84 / UTM zone 33N", "local ENU frame of ...").
  /// Added to the points' coordinates to get the CRS's (the points are kept small in float).
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

/// A local frame of this name.
RasterCrs LocalCrs(const std::string& name);
/// UTM zone `zone` (1..60), northern or southern hemisphere, EPSG 326zz / 327zz.
RasterCrs UtmCrs(int zone, bool north);

/// Writes `raster` (NaN cells -> raster.nodata) as a Float32 GeoTIFF, shifted by crs.offset
/// (x, y; `add_z` also adds offset.z to the values: heights), atomically. Throws core::Error
/// naming `path` (kInvalidArgument for a bad raster or EPSG code, kIo when GDAL fails).
void WriteTerrainGeoTiff(const std::string& path, io::GridRaster raster, const RasterCrs& crs,
                         const std::string& description, bool add_z,
                         const std::vector<std::pair<std::string, std::string>>& metadata = {});

}  // namespace fieldslam::mappers::terrain
