// Raster exports: the GeoTIFF read back through GDAL (size, geotransform, nodata, values, the
// orthographic CRS and its agreement with core's ENU frame), bad input and unwritable folders,
// ReadRaster on GeoTIFF and ESRI ASCII grids, and the PNG heat map's size and content.
#include "io/raster_io.hpp"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>

#include "core/error.hpp"
#include "core/geodesy.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("fieldslam_raster_io_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  test::RemoveAtExit(dir.parent_path().string());
  return dir.string();
}

/// A 2-D Gaussian bump over 80 m x 60 m at 0.5 m cells, with a nodata rectangle in the north
/// west and a few NaN cells.
GridRaster GaussianBump() {
  GridRaster r;
  r.cell_m = 0.5;
  r.cols = 160;
  r.rows = 120;
  r.min_x = -20.0;
  r.max_y = 45.0;
  r.values.resize(static_cast<std::size_t>(r.cols) * r.rows);
  for (int row = 0; row < r.rows; ++row) {
    for (int col = 0; col < r.cols; ++col) {
      const double x = r.min_x + (col + 0.5) * r.cell_m;
      const double y = r.max_y - (row + 0.5) * r.cell_m;
      const double dx = x - 25.0, dy = y - 10.0;
      float v = static_cast<float>(2.4 * std::exp(-(dx * dx / 300.0 + dy * dy / 150.0)));
      if (col < 40 && row < 30) v = r.nodata;
      r.values[static_cast<std::size_t>(row) * r.cols + col] = v;
    }
  }
  r.values[static_cast<std::size_t>(100) * r.cols + 150] = NAN;
  return r;
}

struct DatasetCloser {
  void operator()(GDALDataset* ds) const { GDALClose(GDALDataset::ToHandle(ds)); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

DatasetPtr Open(const std::string& path) {
  GDALAllRegister();
  return DatasetPtr(GDALDataset::FromHandle(GDALOpen(path.c_str(), GA_ReadOnly)));
}

const core::Geodetic kOrigin{47.3977, 8.5456, 488.0};  // a field near Zurich, 488 m up

TEST(RasterIo, GeoTiffRoundTripThroughGdal) {
  const std::string dir = TempDir("round_trip");
  const std::string path = dir + "/fuel.tif";
  const GridRaster r = GaussianBump();
  WriteGeoTiff(path, r, kOrigin, "fuel density (kg/m^2)");

  const DatasetPtr ds = Open(path);
  ASSERT_TRUE(ds) << path;
  EXPECT_STREQ(ds->GetDriver()->GetDescription(), "GTiff");
  EXPECT_EQ(ds->GetRasterXSize(), r.cols);
  EXPECT_EQ(ds->GetRasterYSize(), r.rows);
  ASSERT_EQ(ds->GetRasterCount(), 1);
  const char* compression = ds->GetMetadataItem("COMPRESSION", "IMAGE_STRUCTURE");
  ASSERT_NE(compression, nullptr);
  EXPECT_STREQ(compression, "DEFLATE");

  double gt[6];
  ASSERT_EQ(ds->GetGeoTransform(gt), CE_None);
  EXPECT_DOUBLE_EQ(gt[0], r.min_x);
  EXPECT_DOUBLE_EQ(gt[1], r.cell_m);
  EXPECT_DOUBLE_EQ(gt[2], 0.0);
  EXPECT_DOUBLE_EQ(gt[3], r.max_y);
  EXPECT_DOUBLE_EQ(gt[4], 0.0);
  EXPECT_DOUBLE_EQ(gt[5], -r.cell_m);

  GDALRasterBand* band = ds->GetRasterBand(1);
  EXPECT_EQ(band->GetRasterDataType(), GDT_Float32);
  int has_nodata = 0;
  EXPECT_DOUBLE_EQ(band->GetNoDataValue(&has_nodata), -9999.0);
  EXPECT_TRUE(has_nodata);
  EXPECT_STREQ(band->GetDescription(), "fuel density (kg/m^2)");
  std::vector<float> back(r.values.size());
  ASSERT_EQ(
      band->RasterIO(GF_Read, 0, 0, r.cols, r.rows, back.data(), r.cols, r.rows, GDT_Float32, 0, 0),
      CE_None);
  for (std::size_t i = 0; i < back.size(); ++i) {
    if (std::isnan(r.values[i])) {
      EXPECT_TRUE(std::isnan(back[i])) << i;
    } else {
      ASSERT_EQ(back[i], r.values[i]) << i;  // lossless
    }
  }
  // Nothing but the file itself is left in the folder (no temporary, no side-car).
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().filename(), "fuel.tif");
  }
  EXPECT_EQ(files, 1u);
}

TEST(RasterIo, GeoTiffCrsIsTheOrthographicProjectionAtTheOriginAndMatchesEnu) {
  const std::string path = TempDir("crs") + "/bump.tif";
  const GridRaster r = GaussianBump();
  WriteGeoTiff(path, r, kOrigin, "bump");
  const DatasetPtr ds = Open(path);
  ASSERT_TRUE(ds);
  const OGRSpatialReference* srs = ds->GetSpatialRef();
  ASSERT_NE(srs, nullptr);
  EXPECT_TRUE(srs->IsProjected());
  ASSERT_NE(srs->GetAttrValue("PROJECTION"), nullptr);
  EXPECT_STREQ(srs->GetAttrValue("PROJECTION"), SRS_PT_ORTHOGRAPHIC);
  EXPECT_NEAR(srs->GetProjParm(SRS_PP_LATITUDE_OF_ORIGIN), kOrigin.latitude_deg, 1e-9);
  EXPECT_NEAR(srs->GetProjParm(SRS_PP_CENTRAL_MERIDIAN), kOrigin.longitude_deg, 1e-9);
  EXPECT_NEAR(srs->GetSemiMajor(), 6378137.0, 1e-6);
  EXPECT_NEAR(srs->GetInvFlattening(), 298.257223563, 1e-6);
  EXPECT_DOUBLE_EQ(srs->GetLinearUnits(), 1.0);

  OGRSpatialReference wgs84;
  ASSERT_EQ(wgs84.SetWellKnownGeogCS("WGS84"), OGRERR_NONE);
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);  // x = longitude, y = latitude
  OGRSpatialReference layer(*srs);
  layer.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> to_lla(
      OGRCreateCoordinateTransformation(&layer, &wgs84));
  ASSERT_TRUE(to_lla);

  double gt[6];
  ASSERT_EQ(ds->GetGeoTransform(gt), CE_None);
  const core::LocalEnuFrame enu(kOrigin);
  // Cell centres at known ENU offsets, the grid's corners among them (up to 60 m away).
  const int cells[][2] = {{0, 0}, {159, 0}, {0, 119}, {159, 119}, {80, 70}, {40, 90}};
  for (const auto& [col, row] : cells) {
    const double x_enu = r.min_x + (col + 0.5) * r.cell_m;
    const double y_enu = r.max_y - (row + 0.5) * r.cell_m;
    double x = gt[0] + (col + 0.5) * gt[1] + (row + 0.5) * gt[2];
    double y = gt[3] + (col + 0.5) * gt[4] + (row + 0.5) * gt[5];
    EXPECT_DOUBLE_EQ(x, x_enu);
    EXPECT_DOUBLE_EQ(y, y_enu);
    ASSERT_TRUE(to_lla->Transform(1, &x, &y));
    const core::Geodetic g{y, x, kOrigin.altitude_m};
    const Eigen::Vector3d back = enu.ToEnu(g);
    EXPECT_NEAR(back.x(), x_enu, 0.01) << "cell " << col << ", " << row;
    EXPECT_NEAR(back.y(), y_enu, 0.01) << "cell " << col << ", " << row;
    // And the other way: core's geodetic coordinates of the ENU cell centre.
    const core::Geodetic expected = enu.ToGeodetic(Eigen::Vector3d(x_enu, y_enu, 0.0));
    const double m_per_deg_lat = 111.2e3;
    const double m_per_deg_lon = m_per_deg_lat * std::cos(kOrigin.latitude_deg * M_PI / 180.0);
    EXPECT_NEAR((y - expected.latitude_deg) * m_per_deg_lat, 0.0, 0.01);
    EXPECT_NEAR((x - expected.longitude_deg) * m_per_deg_lon, 0.0, 0.01);
  }
}

TEST(RasterIo, GeoTiffCrsIsExactEnuOnTheEllipsoidAndOffByHeightTimesDistanceOverR) {
  // The header's accuracy statement: exact at h = 0 even 1 km out; about h * d / R above it.
  const std::string path = TempDir("crs_km") + "/km.tif";
  GridRaster r;
  r.cols = r.rows = 2;
  r.cell_m = 1000.0;
  r.min_x = -1000.0;
  r.max_y = 1000.0;
  r.values = {1, 2, 3, 4};
  for (const double h : {0.0, 490.0}) {
    const core::Geodetic origin{-33.87, 151.21, h};
    WriteGeoTiff(path, r, origin, "km");
    const DatasetPtr ds = Open(path);
    ASSERT_TRUE(ds);
    OGRSpatialReference layer(*ds->GetSpatialRef()), wgs84;
    ASSERT_EQ(wgs84.SetWellKnownGeogCS("WGS84"), OGRERR_NONE);
    layer.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    std::unique_ptr<OGRCoordinateTransformation> to_lla(
        OGRCreateCoordinateTransformation(&layer, &wgs84));
    ASSERT_TRUE(to_lla);
    double x = 1000.0, y = -1000.0;
    ASSERT_TRUE(to_lla->Transform(1, &x, &y));
    const Eigen::Vector3d enu = core::LocalEnuFrame(origin).ToEnu({y, x, h});
    const double expected_error = h * 1000.0 / 6371e3;  // 0 or 7.7 cm
    EXPECT_NEAR(std::abs(enu.x() - 1000.0), expected_error, 0.1 * expected_error + 1e-4) << h;
    EXPECT_NEAR(std::abs(enu.y() + 1000.0), expected_error, 0.1 * expected_error + 1e-4) << h;
  }
}

TEST(RasterIo, BadRastersThrowNamingThePath) {
  const std::string path = TempDir("bad") + "/bad.tif";
  const auto expect_invalid = [&](const GridRaster& r, const std::string& what) {
    for (int png = 0; png < 2; ++png) {
      const core::Error e = test::Catch([&] {
        if (png) {
          WriteHeatmapPng(path + ".png", r, {});
        } else {
          WriteGeoTiff(path, r, kOrigin, "x");
        }
      });
      EXPECT_EQ(e.kind(), core::ErrorKind::kInvalidArgument) << e.what();
      EXPECT_EQ(e.location().file, png ? path + ".png" : path);
      EXPECT_NE(e.message().find(what), std::string::npos) << e.what();
    }
  };
  GridRaster r = GaussianBump();
  r.values.pop_back();
  expect_invalid(r, "19199 values for 120 rows x 160 cols");
  r = GaussianBump();
  r.cols = 0;
  expect_invalid(r, "cols and rows must be positive");
  r = GaussianBump();
  r.rows = -3;
  expect_invalid(r, "cols and rows must be positive");
  r = GaussianBump();
  r.cell_m = 0.0;
  expect_invalid(r, "cell_m must be a positive");
  r = GaussianBump();
  r.min_x = NAN;
  expect_invalid(r, "min_x and max_y must be finite");

  const core::Error origin = test::Catch([&] {
    WriteGeoTiff(path, GaussianBump(), {91.0, 0.0, 0.0}, "x");
  });
  EXPECT_EQ(origin.kind(), core::ErrorKind::kInvalidArgument);
  EXPECT_EQ(origin.location().file, path);

  HeatmapStyle style;
  style.min = 2.0;
  style.max = 1.0;
  const core::Error range = test::Catch([&] { WriteHeatmapPng(path, GaussianBump(), style); });
  EXPECT_EQ(range.kind(), core::ErrorKind::kInvalidArgument);
  EXPECT_NE(range.message().find("min > max"), std::string::npos);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".png"));
}

TEST(RasterIo, UnwritableFolderThrowsKIoNamingThePathAndLeavesNothing) {
  // A regular file where the folder should be: not writable even as root.
  const std::string dir = TempDir("unwritable");
  test::WriteBytes(dir + "/not_a_folder", "x");
  for (const std::string& path :
       {dir + "/not_a_folder/map.tif", dir + "/not_a_folder/sub/map.tif"}) {
    const core::Error e = test::Catch([&] { WriteGeoTiff(path, GaussianBump(), kOrigin, "x"); });
    EXPECT_EQ(e.kind(), core::ErrorKind::kIo) << e.what();
    EXPECT_EQ(e.location().file, path);
    EXPECT_NE(e.message().find("GDAL cannot create the GeoTIFF: "), std::string::npos) << e.what();
    const core::Error p = test::Catch([&] { WriteHeatmapPng(path + ".png", GaussianBump(), {}); });
    EXPECT_EQ(p.kind(), core::ErrorKind::kIo) << p.what();
    EXPECT_EQ(p.location().file, path + ".png");
  }
  // Only the blocking file is in the folder.
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1u);
}

TEST(RasterIo, GeoTiffReplacesAnOlderFileWhole) {
  const std::string path = TempDir("replace") + "/layer.tif";
  test::WriteBytes(path, "an older layer");
  GridRaster r;
  r.cols = 3;
  r.rows = 2;
  r.cell_m = 2.0;
  r.values = {1, 2, 3, 4, 5, 6};
  WriteGeoTiff(path, r, kOrigin, "small");
  const DatasetPtr ds = Open(path);
  ASSERT_TRUE(ds);
  EXPECT_EQ(ds->GetRasterXSize(), 3);
  float v[6] = {};
  ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, 3, 2, v, 3, 2, GDT_Float32, 0, 0),
            CE_None);
  EXPECT_EQ(v[5], 6.0f);
}

TEST(RasterIo, ReadRasterGivesBackTheGridNodataAndCrs) {
  const std::string dir = TempDir("read");
  const GridRaster r = GaussianBump();
  WriteGeoTiff(dir + "/bump.tif", r, kOrigin, "bump");
  const GeoRaster back = ReadRaster(dir + "/bump.tif");
  EXPECT_EQ(back.grid.cols, r.cols);
  EXPECT_EQ(back.grid.rows, r.rows);
  EXPECT_DOUBLE_EQ(back.grid.min_x, r.min_x);
  EXPECT_DOUBLE_EQ(back.grid.max_y, r.max_y);
  EXPECT_DOUBLE_EQ(back.grid.cell_m, r.cell_m);
  EXPECT_TRUE(back.has_nodata);
  EXPECT_EQ(back.grid.nodata, -9999.0f);
  EXPECT_NE(back.crs_wkt.find("Orthographic"), std::string::npos) << back.crs_wkt;
  ASSERT_EQ(back.grid.values.size(), r.values.size());
  for (std::size_t i = 0; i < r.values.size(); ++i) {
    if (std::isnan(r.values[i]) || r.values[i] == r.nodata) {
      EXPECT_TRUE(std::isnan(back.grid.values[i])) << i;  // nodata and NaN both read as NaN
    } else {
      ASSERT_EQ(back.grid.values[i], r.values[i]) << i;
    }
  }
  // An ESRI ASCII grid (no CRS, its own nodata).
  test::WriteBytes(dir + "/small.asc",
                   "ncols 2\nnrows 2\nxllcorner 10\nyllcorner 20\ncellsize 0.5\n"
                   "NODATA_value -1\n1 2\n-1 4\n");
  const GeoRaster asc = ReadRaster(dir + "/small.asc");
  EXPECT_EQ(asc.grid.cols, 2);
  EXPECT_DOUBLE_EQ(asc.grid.min_x, 10.0);
  EXPECT_DOUBLE_EQ(asc.grid.max_y, 21.0);
  EXPECT_TRUE(std::isnan(asc.grid.values[2]));
  EXPECT_EQ(asc.grid.values[3], 4.0f);
  EXPECT_EQ(asc.crs_wkt, "");

  const core::Error missing = test::Catch([&] { ReadRaster(dir + "/missing.tif"); });
  EXPECT_EQ(missing.kind(), core::ErrorKind::kNotFound);
  EXPECT_EQ(missing.location().file, dir + "/missing.tif");
  test::WriteBytes(dir + "/junk.tif", "not a raster");
  const core::Error junk = test::Catch([&] { ReadRaster(dir + "/junk.tif"); });
  EXPECT_EQ(junk.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(junk.location().file, dir + "/junk.tif");
}

TEST(RasterIo, HeatmapPngHasTheMapAndLegend) {
  const std::string dir = TempDir("png");
  const std::string path = dir + "/fuel.png";
  const GridRaster r = GaussianBump();
  HeatmapStyle style;
  style.title = "Fuel density";
  style.unit = "kg/m²";
  WriteHeatmapPng(path, r, style);
  // With FIELDSLAM_KEEP_TEST_DATA set, the image stays for a look (its path is printed).
  std::cout << "heat map: " << path << "\n";

  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  // Auto scale: 4 px per cell (160 cols -> 640 px map), plus the legend and margins.
  EXPECT_GT(img.cols, 640);
  EXPECT_LT(img.cols, 1000);
  EXPECT_GT(img.rows, 480);
  EXPECT_LT(img.rows, 800);
  // Non-trivial: many distinct colours (the colour map), some nodata grey, dark text.
  std::set<int> colours;
  int grey = 0, dark = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      colours.insert(p[0] << 16 | p[1] << 8 | p[2]);
      if (p == cv::Vec3b(215, 215, 215)) ++grey;
      if (p[0] < 60 && p[1] < 60 && p[2] < 60) ++dark;
    }
  }
  EXPECT_GT(colours.size(), 200u);
  EXPECT_GE(grey, 40 * 30 * 16);  // the nodata rectangle at 4 x 4 px per cell
  EXPECT_GT(dark, 500);

  // An explicit scale and a fixed range give exactly that map size inside the image.
  style.pixels_per_cell = 2;
  style.min = 0.0;
  style.max = 1.0;
  WriteHeatmapPng(dir + "/small.png", r, style);
  const cv::Mat img2 = cv::imread(dir + "/small.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(img2.empty());
  EXPECT_GT(img2.cols, 320);
  EXPECT_GT(img2.rows, 240);
  EXPECT_LT(img2.cols, img.cols);
}

TEST(RasterIo, HeatmapOfAnEmptyOrConstantGridIsStillDrawn) {
  const std::string dir = TempDir("png_edge");
  GridRaster r;
  r.cols = 4;
  r.rows = 3;
  r.cell_m = 1.0;
  r.values.assign(12, r.nodata);
  WriteHeatmapPng(dir + "/empty.png", r, {});
  r.values.assign(12, 5.0f);
  WriteHeatmapPng(dir + "/constant.png", r, {"constant", "m", {}, {}, 0});
  EXPECT_FALSE(cv::imread(dir + "/empty.png").empty());
  EXPECT_FALSE(cv::imread(dir + "/constant.png").empty());
}

}  // namespace
}  // namespace fieldslam::io
