// eval/dsm_compare.hpp on the terrain layer's own GeoTIFF: B (an ESRI ASCII grid on another
// grid) resampled onto A, overall and per 12 cm profile band, and the profile plot.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/error.hpp"
#include "eval/dsm_compare.hpp"
#include "mappers/terrain/terrain_geotiff.hpp"
#include "test/support/data.hpp"

namespace fieldslam {
namespace {

/// z = 0.1 x + 0.05 y on a 0.04 m grid over [0, 4]^2 (the DSM paper's GSD).
io::GridRaster Plane() {
  io::GridRaster r;
  r.cols = r.rows = 100;
  r.cell_m = 0.04;
  r.min_x = 0.0;
  r.max_y = 4.0;
  for (int row = 0; row < r.rows; ++row)
    for (int col = 0; col < r.cols; ++col) {
      const double x = (col + 0.5) * r.cell_m, y = r.max_y - (row + 0.5) * r.cell_m;
      r.values.push_back(static_cast<float>(0.1 * x + 0.05 * y));
    }
  r.values[0] = std::nanf("");  // a nodata cell
  return r;
}

TEST(TerrainDsmEval, GeoTiffAgainstAsciiGridOverallAndAlongBands) {
  const std::string dir = test::MakeTempDir("terrain_dsm_eval");
  mappers::terrain::WriteTerrainGeoTiff(dir + "/a.tif", Plane(), mappers::terrain::LocalCrs("t"),
                                        "dsm", true);
  {  // B: the same plane + 0.25 m on a 0.1 m grid shifted by half a cell.
    std::ofstream b(dir + "/b.asc");
    b << "ncols 42\nnrows 42\nxllcorner -0.15\nyllcorner -0.15\ncellsize 0.1\n"
         "NODATA_value -9999\n";
    for (int row = 0; row < 42; ++row) {
      for (int col = 0; col < 42; ++col) {
        const double x = -0.15 + (col + 0.5) * 0.1, y = -0.15 + 4.2 - (row + 0.5) * 0.1;
        b << 0.1 * x + 0.05 * y + 0.25 << ' ';
      }
      b << '\n';
    }
  }
  const eval::ElevationRaster a = eval::ReadElevationRaster(dir + "/a.tif");
  const eval::ElevationRaster b = eval::ReadElevationRaster(dir + "/b.asc");
  EXPECT_TRUE(std::isnan(a.z[0]));
  const eval::BandComparison all = eval::CompareOnGrid(a, b);
  EXPECT_EQ(all.stats.samples, 100u * 100u - 1u);
  EXPECT_NEAR(all.stats.rmse_m, 0.25, 1e-4);
  EXPECT_NEAR(all.stats.bias_m, 0.25, 1e-4);
  ASSERT_TRUE(all.stats.pearson);
  EXPECT_NEAR(*all.stats.pearson, 1.0, 1e-6);
  eval::Profile p;
  p.name = "diagonal";
  p.vertices = {{0.5, 0.5}, {3.5, 3.5}};
  const auto bands = eval::CompareAlongBands(a, b, {p}, 0.12);
  ASSERT_EQ(bands.size(), 1u);
  // 3 cells (0.12 m / 0.04 m) across the band along 4.2 m of diagonal.
  EXPECT_GT(bands[0].stats.samples, 150u);
  EXPECT_LT(bands[0].stats.samples, 400u);
  EXPECT_NEAR(bands[0].stats.bias_m, 0.25, 1e-4);
  EXPECT_TRUE(std::is_sorted(bands[0].distance_m.begin(), bands[0].distance_m.end()));
  EXPECT_NE(eval::ProfilePlotSvg(bands).find("<polyline"), std::string::npos);
  EXPECT_THROW(eval::ReadElevationRaster(dir + "/missing.tif"), core::Error);
  std::ofstream(dir + "/junk.tif") << "not a raster";
  EXPECT_THROW(eval::ReadElevationRaster(dir + "/junk.tif"), core::Error);
}

}  // namespace
}  // namespace fieldslam
