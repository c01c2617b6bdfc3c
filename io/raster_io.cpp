#include "io/raster_io.hpp"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "io/raster_check.hpp"

namespace fieldslam::io {

void ThrowForFile(core::ErrorKind kind, const std::string& path, const std::string& what) {
  core::ErrorLocation loc;
  loc.file = path;
  throw core::Error(kind, loc, what);
}

void CheckRaster(const std::string& path, const GridRaster& r) {
  const auto bad = [&](const std::string& what) {
    ThrowForFile(core::ErrorKind::kInvalidArgument, path, "bad raster: " + what);
  };
  if (r.cols <= 0 || r.rows <= 0) {
    bad("cols and rows must be positive, found " + std::to_string(r.cols) + " x " +
        std::to_string(r.rows));
  }
  if (!(r.cell_m > 0.0) || !std::isfinite(r.cell_m)) {
    bad("cell_m must be a positive finite size, found " + std::to_string(r.cell_m));
  }
  if (!std::isfinite(r.min_x) || !std::isfinite(r.max_y)) bad("min_x and max_y must be finite");
  const std::size_t n = static_cast<std::size_t>(r.cols) * static_cast<std::size_t>(r.rows);
  if (r.values.size() != n) {
    bad(std::to_string(r.values.size()) + " values for " + std::to_string(r.rows) + " rows x " +
        std::to_string(r.cols) + " cols (expected " + std::to_string(n) + ")");
  }
}

namespace {

void RegisterGdalOnce() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

/// Silences GDAL's error handler on this thread while alive (GDAL's handler stack is
/// thread-local), and resets the last error so LastError() reports this call's failure only.
class QuietGdal {
 public:
  QuietGdal() {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdal() { CPLPopErrorHandler(); }
  QuietGdal(const QuietGdal&) = delete;
  QuietGdal& operator=(const QuietGdal&) = delete;
  static bool Failed() { return CPLGetLastErrorType() >= CE_Failure; }
  static std::string LastError() {
    const char* msg = CPLGetLastErrorMsg();
    return msg != nullptr && *msg != '\0' ? std::string(": ") + msg : std::string();
  }
};

struct GdalCloser {
  void operator()(GDALDataset* ds) const { GDALClose(GDALDataset::ToHandle(ds)); }
};

/// Removes the temporary file (and any side-car GDAL wrote beside it) unless released.
class TempFileGuard {
 public:
  explicit TempFileGuard(std::string path) : path_(std::move(path)) {}
  ~TempFileGuard() {
    if (path_.empty()) return;
    std::error_code ec;
    std::filesystem::remove(path_, ec);
    std::filesystem::remove(path_ + ".aux.xml", ec);
  }
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;
  void Release() { path_.clear(); }

 private:
  std::string path_;
};

std::string OrthographicWkt(const std::string& path, const core::Geodetic& origin) {
  if (!std::isfinite(origin.latitude_deg) || !std::isfinite(origin.longitude_deg) ||
      std::abs(origin.latitude_deg) > 90.0 || std::abs(origin.longitude_deg) > 180.0) {
    ThrowForFile(
        core::ErrorKind::kInvalidArgument, path,
        "bad ENU origin: latitude must be in [-90, 90] and longitude in [-180, 180] degrees");
  }
  char proj4[256];
  std::snprintf(proj4, sizeof(proj4),
                "+proj=ortho +lat_0=%.12f +lon_0=%.12f +x_0=0 +y_0=0 +datum=WGS84 +units=m "
                "+no_defs",
                origin.latitude_deg, origin.longitude_deg);
  OGRSpatialReference srs;
  char* wkt = nullptr;
  if (srs.importFromProj4(proj4) != OGRERR_NONE || srs.exportToWkt(&wkt) != OGRERR_NONE ||
      wkt == nullptr) {
    CPLFree(wkt);
    ThrowForFile(
        core::ErrorKind::kIo, path,
        std::string("cannot build the orthographic CRS '") + proj4 + "'" + QuietGdal::LastError());
  }
  std::string out(wkt);
  CPLFree(wkt);
  return out;
}

}  // namespace

void WriteGeoTiff(const std::string& path, const GridRaster& raster, const core::Geodetic& origin,
                  const std::string& description) {
  CheckRaster(path, raster);
  RegisterGdalOnce();
  QuietGdal quiet;
  const std::string wkt = OrthographicWkt(path, origin);

  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (driver == nullptr) ThrowForFile(core::ErrorKind::kIo, path, "GDAL has no GTiff driver");

  std::error_code ec;
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  const std::string temp_path = path + ".tmp-" + std::to_string(::getpid());
  TempFileGuard guard(temp_path);

  CPLStringList options;
  options.SetNameValue("COMPRESS", "DEFLATE");
  options.SetNameValue("PREDICTOR", "3");  // floating-point predictor
  std::unique_ptr<GDALDataset, GdalCloser> ds(
      driver->Create(temp_path.c_str(), raster.cols, raster.rows, 1, GDT_Float32, options.List()));
  if (!ds) {
    ThrowForFile(core::ErrorKind::kIo, path,
                 "GDAL cannot create the GeoTIFF" + QuietGdal::LastError());
  }
  double geotransform[6] = {raster.min_x, raster.cell_m, 0.0, raster.max_y, 0.0, -raster.cell_m};
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (ds->SetGeoTransform(geotransform) != CE_None || ds->SetProjection(wkt.c_str()) != CE_None ||
      band->SetNoDataValue(static_cast<double>(raster.nodata)) != CE_None) {
    ThrowForFile(core::ErrorKind::kIo, path,
                 "GDAL cannot georeference the GeoTIFF" + QuietGdal::LastError());
  }
  band->SetDescription(description.c_str());
  ds->SetMetadataItem("TIFFTAG_IMAGEDESCRIPTION", description.c_str());
  ds->SetMetadataItem("TIFFTAG_SOFTWARE", "fieldslam");
  // GDAL takes a non-const buffer for both directions; GF_Write only reads it.
  float* data = const_cast<float*>(raster.values.data());
  if (band->RasterIO(GF_Write, 0, 0, raster.cols, raster.rows, data, raster.cols, raster.rows,
                     GDT_Float32, 0, 0) != CE_None) {
    ThrowForFile(core::ErrorKind::kIo, path,
                 "GDAL cannot write the values" + QuietGdal::LastError());
  }
  ds.reset();  // flushes and closes; GDAL 3.6's GDALClose reports failure only as the last error
  if (QuietGdal::Failed()) {
    ThrowForFile(core::ErrorKind::kIo, path,
                 "GDAL failed writing the GeoTIFF" + QuietGdal::LastError());
  }
  if (std::filesystem::exists(temp_path + ".aux.xml", ec)) {
    ThrowForFile(
        core::ErrorKind::kIo, path,
        "GDAL could not store the georeferencing inside the GeoTIFF (it wrote a side-car)");
  }
  std::filesystem::rename(temp_path, path, ec);
  if (ec) {
    ThrowForFile(core::ErrorKind::kIo, path,
                 "cannot move the finished file into place: " + ec.message());
  }
  guard.Release();
}

GeoRaster ReadRaster(const std::string& path) {
  if (!std::filesystem::exists(path)) core::ThrowNotFound(path, "no such raster");
  RegisterGdalOnce();
  QuietGdal quiet;
  std::unique_ptr<GDALDataset, GdalCloser> ds(
      GDALDataset::FromHandle(GDALOpen(path.c_str(), GA_ReadOnly)));
  if (!ds) {
    ThrowForFile(core::ErrorKind::kInput, path,
                 "GDAL cannot read it as a raster" + QuietGdal::LastError());
  }
  if (ds->GetRasterCount() < 1) ThrowForFile(core::ErrorKind::kInput, path, "no raster band");
  double gt[6];
  if (ds->GetGeoTransform(gt) != CE_None || gt[2] != 0.0 || gt[4] != 0.0 || !(gt[1] > 0.0) ||
      std::abs(gt[1] + gt[5]) > 1e-9 * gt[1]) {
    ThrowForFile(core::ErrorKind::kInput, path, "expected a north-up raster with square cells");
  }
  GeoRaster out;
  GridRaster& r = out.grid;
  r.cols = ds->GetRasterXSize();
  r.rows = ds->GetRasterYSize();
  r.min_x = gt[0];
  r.max_y = gt[3];
  r.cell_m = gt[1];
  r.values.resize(static_cast<std::size_t>(r.cols) * static_cast<std::size_t>(r.rows));
  GDALRasterBand* band = ds->GetRasterBand(1);
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  out.has_nodata = has_nodata != 0;
  if (out.has_nodata) r.nodata = static_cast<float>(nodata);
  if (band->RasterIO(GF_Read, 0, 0, r.cols, r.rows, r.values.data(), r.cols, r.rows, GDT_Float32, 0,
                     0) != CE_None) {
    ThrowForFile(core::ErrorKind::kInput, path,
                 "GDAL cannot read the values" + QuietGdal::LastError());
  }
  for (float& v : r.values)
    if (!std::isfinite(v) || (out.has_nodata && static_cast<double>(v) == nodata)) v = NAN;
  if (const char* wkt = ds->GetProjectionRef(); wkt != nullptr) out.crs_wkt = wkt;
  return out;
}

}  // namespace fieldslam::io
