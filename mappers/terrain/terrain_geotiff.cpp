#include "mappers/terrain/terrain_geotiff.hpp"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>

#include "core/error.hpp"

namespace fieldslam::mappers::terrain {
namespace {

[[noreturn]] void Fail(core::ErrorKind kind, const std::string& path, const std::string& what) {
  core::ErrorLocation at;
  at.file = path;
  const char* msg = CPLGetLastErrorMsg();
  const std::string gdal = msg != nullptr && *msg != '\0' ? std::string(": ") + msg : "";
  throw core::Error(kind, at, what + (kind == core::ErrorKind::kIo ? gdal : std::string()));
}

struct GdalCloser {
  void operator()(GDALDataset* ds) const { GDALClose(GDALDataset::ToHandle(ds)); }
};

std::string CrsWkt(const std::string& path, const RasterCrs& crs) {
  OGRSpatialReference srs;
  if (crs.epsg > 0) {
    if (srs.importFromEPSG(crs.epsg) != OGRERR_NONE)
      Fail(core::ErrorKind::kInvalidArgument, path,
           "unknown EPSG code " + std::to_string(crs.epsg));
  } else {
    srs.SetLocalCS(crs.name.c_str());
    srs.SetLinearUnits(SRS_UL_METER, 1.0);
  }
  char* wkt = nullptr;
  if (srs.exportToWkt(&wkt) != OGRERR_NONE || wkt == nullptr) {
    CPLFree(wkt);
    Fail(core::ErrorKind::kIo, path, "cannot build the CRS '" + crs.name + "'");
  }
  std::string out(wkt);
  CPLFree(wkt);
  return out;
}

}  // namespace

RasterCrs LocalCrs(const std::string& name) {
  RasterCrs c;
  c.name = name;
  return c;
}

RasterCrs UtmCrs(int zone, bool north) {
  RasterCrs c;
  c.epsg = (north ? 32600 : 32700) + zone;
  c.name = "WGS 84 / UTM zone " + std::to_string(zone) + (north ? "N" : "S");
  return c;
}

void WriteTerrainGeoTiff(const std::string& path, io::GridRaster raster, const RasterCrs& crs,
                         const std::string& description, bool add_z,
                         const std::vector<std::pair<std::string, std::string>>& metadata) {
  if (raster.cols <= 0 || raster.rows <= 0 || !(raster.cell_m > 0.0) ||
      raster.values.size() != static_cast<std::size_t>(raster.cols) * raster.rows)
    Fail(core::ErrorKind::kInvalidArgument, path, "bad raster (dimensions or values)");
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
  CPLPushErrorHandler(CPLQuietErrorHandler);
  struct Pop {
    ~Pop() { CPLPopErrorHandler(); }
  } pop;
  CPLErrorReset();
  const std::string wkt = CrsWkt(path, crs);
  for (float& v : raster.values)
    v = std::isfinite(v) ? static_cast<float>(v + (add_z ? crs.offset.z() : 0.0)) : raster.nodata;
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (driver == nullptr) Fail(core::ErrorKind::kIo, path, "GDAL has no GTiff driver");
  const std::string temp = path + ".tmp-" + std::to_string(::getpid());
  CPLStringList options;
  options.SetNameValue("COMPRESS", "DEFLATE");
  options.SetNameValue("PREDICTOR", "3");
  std::unique_ptr<GDALDataset, GdalCloser> ds(
      driver->Create(temp.c_str(), raster.cols, raster.rows, 1, GDT_Float32, options.List()));
  if (!ds) Fail(core::ErrorKind::kIo, path, "GDAL cannot create the GeoTIFF");
  double gt[6] = {raster.min_x + crs.offset.x(), raster.cell_m, 0.0,
                  raster.max_y + crs.offset.y(), 0.0,           -raster.cell_m};
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (ds->SetGeoTransform(gt) != CE_None || ds->SetProjection(wkt.c_str()) != CE_None ||
      band->SetNoDataValue(static_cast<double>(raster.nodata)) != CE_None)
    Fail(core::ErrorKind::kIo, path, "GDAL cannot georeference the GeoTIFF");
  band->SetDescription(description.c_str());
  ds->SetMetadataItem("TIFFTAG_IMAGEDESCRIPTION", description.c_str());
  ds->SetMetadataItem("TIFFTAG_SOFTWARE", "fieldslam");
  ds->SetMetadataItem("FIELDSLAM_FRAME", crs.name.c_str());
  for (const auto& [k, v] : metadata) ds->SetMetadataItem(k.c_str(), v.c_str());
  if (band->RasterIO(GF_Write, 0, 0, raster.cols, raster.rows, raster.values.data(), raster.cols,
                     raster.rows, GDT_Float32, 0, 0) != CE_None)
    Fail(core::ErrorKind::kIo, path, "GDAL cannot write the values");
  ds.reset();
  std::error_code ec;
  std::filesystem::remove(temp + ".aux.xml", ec);  // metadata GDAL could not keep inline
  if (CPLGetLastErrorType() >= CE_Failure) {
    std::filesystem::remove(temp, ec);
    Fail(core::ErrorKind::kIo, path, "GDAL failed writing the GeoTIFF");
  }
  std::filesystem::rename(temp, path, ec);
  if (ec) Fail(core::ErrorKind::kIo, path, "cannot move the file into place: " + ec.message());
}

}  // namespace fieldslam::mappers::terrain
