// mappers/terrain/terrain_pipeline.hpp, traversability.hpp, terrain_outputs.hpp: DEM/DSM,
// slope, both traversability methods on obstacles, slopes and ramps, bad input, the files.
#include "mappers/terrain/terrain_pipeline.hpp"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "core/error.hpp"
#include "io/labeled_cloud_io.hpp"
#include "mappers/terrain/ground_mesh.hpp"
#include "mappers/terrain/terrain_grid.hpp"
#include "mappers/terrain/terrain_outputs.hpp"
#include "mappers/terrain/traversability.hpp"
#include "terrain_scenes.hpp"
#include "test/support/data.hpp"

namespace fieldslam::mappers::terrain {
namespace {

using test::terrain::BoxOnPlane;
using test::terrain::Surface;

constexpr double kPi = 3.14159265358979323846;

TerrainOptions FastOptions() {
  TerrainOptions o;
  o.grid.gsd_m = 0.2;
  return o;
}

/// Values of the cells whose centres lie in the x-y box.
std::vector<float> CellsIn(const io::GridRaster& g, double x0, double x1, double y0, double y1) {
  std::vector<float> out;
  for (std::size_t i = 0; i < g.values.size(); ++i) {
    const Eigen::Vector2d c = CellCentre(g, i);
    if (c.x() >= x0 && c.x() <= x1 && c.y() >= y0 && c.y() <= y1) out.push_back(g.values[i]);
  }
  return out;
}

TEST(TerrainFuzzy, RulesGiveTheirClasses) {
  const FuzzyTraversability f(TraversabilityOptions{});
  EXPECT_EQ(f.Classify(f.Evaluate(0.005, 35.0)), TraversabilityClass::kLow);
  EXPECT_EQ(f.Classify(f.Evaluate(0.005, 5.0)), TraversabilityClass::kHigh);
  EXPECT_EQ(f.Classify(f.Evaluate(0.005, 0.0)), TraversabilityClass::kHigh);
  EXPECT_EQ(f.Classify(f.Evaluate(0.3, 0.0)), TraversabilityClass::kLow);  // ROCKY
  EXPECT_EQ(f.Classify(f.Evaluate(0.07, 2.0)), TraversabilityClass::kMedium);
  EXPECT_EQ(f.Classify(f.Evaluate(0.005, 17.0)), TraversabilityClass::kMedium);
  // Monotonic in slope on smooth ground.
  double previous = 1.0;
  for (double s = 0; s <= 60; s += 2.5) {
    const double t = f.Evaluate(0.005, s);
    EXPECT_LE(t, previous + 1e-9) << s;
    EXPECT_GE(t, 0.0);
    EXPECT_LE(t, 1.0);
    previous = t;
  }
  TraversabilityOptions bad;
  bad.flat = {1.0, 2.0};
  EXPECT_THROW(FuzzyTraversability{bad}, core::Error);
}

TEST(TerrainTraversability, RobotSizedObstacleIsBlockedInBothMethods) {
  std::vector<bool> is_box;
  // 0.6 x 0.6 x 0.5 m box inside the 1 m heuristic cell [10, 11] x [10, 11].
  const auto points = BoxOnPlane(20.0, 0.05, 10.2, 10.2, 0.6, 0.5, &is_box);
  // The box is ground to a cloth class threshold above its height: 0.25 m here.
  TerrainOptions o = FastOptions();
  o.csf.class_threshold = 0.25;
  const TerrainResult r = ComputeTerrain(points, o, *core::NullLogger());
  EXPECT_EQ(ValueAt(r.heuristic, 10.5, 10.5), 0.0f);
  EXPECT_EQ(ValueAt(r.heuristic, 5.5, 5.5), 1.0f);
  const FuzzyTraversability f(TraversabilityOptions{});
  for (const float v : CellsIn(r.fuzzy, 10.2, 10.8, 10.2, 10.8)) {
    ASSERT_TRUE(std::isfinite(v));
    EXPECT_EQ(f.Classify(v), TraversabilityClass::kLow) << v;
  }
  EXPECT_EQ(f.Classify(ValueAt(r.fuzzy, 5.0, 5.0)), TraversabilityClass::kHigh);
  // The DEM runs under the box (filled), the DSM over it.
  EXPECT_LT(ValueAt(r.dem, 10.5, 10.5), 0.2f);  // wall bases below the threshold are ground
  EXPECT_NEAR(ValueAt(r.dsm, 10.5, 10.5), 0.5, 0.02);
}

TEST(TerrainTraversability, SlopeOf35DegreesIsLowAndSmoothRampOf5IsHigh) {
  const FuzzyTraversability f(TraversabilityOptions{});
  for (const double deg : {35.0, 5.0}) {
    const double k = std::tan(deg * kPi / 180.0);
    TerrainOptions o = FastOptions();
    o.csf.rigidness = 1;
    const auto points = Surface(12.0, 0.05, 0.003, 5, [k](double x, double) { return k * x; });
    const TerrainResult r = ComputeTerrain(points, o, *core::NullLogger());
    const auto cells = CellsIn(r.fuzzy, 2.0, 10.0, 2.0, 10.0);
    ASSERT_FALSE(cells.empty());
    const auto want = deg > 20 ? TraversabilityClass::kLow : TraversabilityClass::kHigh;
    for (const float v : cells) ASSERT_EQ(f.Classify(v), want) << deg << " deg: " << v;
    EXPECT_NEAR(ValueAt(r.slope_deg, 6.0, 6.0), deg, 0.5);
  }
}

TEST(TerrainPipeline, FlatPlaneGivesFlatRastersAndAMesh) {
  const auto points = Surface(10.0, 0.05, 0.01, 2, [](double, double) { return 1.0; });
  const TerrainResult r = ComputeTerrain(points, FastOptions(), *core::NullLogger());
  EXPECT_DOUBLE_EQ(r.GroundFraction(), 1.0);
  EXPECT_NEAR(ValueAt(r.dem, 5.0, 5.0), 1.0, 0.01);
  EXPECT_LT(ValueAt(r.slope_deg, 5.0, 5.0), 1.0);
  EXPECT_NEAR(ValueAt(r.roughness_m, 5.0, 5.0), 0.01, 0.003);
  EXPECT_GT(r.mesh.triangles.size(), 100u);
  EXPECT_LT(r.mesh.rmse_m, 0.015);
  EXPECT_NEAR(r.mesh.mae_m, 0.008, 0.003);  // E|N(0, 0.01)| = 0.008
}

TEST(TerrainPipeline, DemRefineRecentresTheClassBandOnNoisyGround) {
  // 3 cm range noise, 5 cm class band: the cloth rests on the lowest returns.
  const auto points = Surface(10.0, 0.05, 0.03, 4, [](double, double) { return 0.0; });
  TerrainOptions o = FastOptions();
  o.csf.class_threshold = 0.05;
  const TerrainResult plain = ComputeTerrain(points, o, *core::NullLogger());
  o.csf.dem_refine = true;
  const TerrainResult refined = ComputeTerrain(points, o, *core::NullLogger());
  EXPECT_GT(refined.GroundFraction(), plain.GroundFraction() + 0.05);
  EXPECT_LT(std::abs(ValueAt(refined.dem, 5.0, 5.0)), std::abs(ValueAt(plain.dem, 5.0, 5.0)));
}

TEST(TerrainPipeline, HolesAreFilledAndMasked) {
  auto points = Surface(10.0, 0.05, 0.0, 2, [](double x, double) { return 0.1 * x; });
  points.erase(std::remove_if(points.begin(), points.end(),
                              [](const Eigen::Vector3f& p) {
                                return std::hypot(p.x() - 5.0f, p.y() - 5.0f) < 1.0f;
                              }),
               points.end());
  const TerrainResult r = ComputeTerrain(points, FastOptions(), *core::NullLogger());
  const auto cell = CellOf(r.dem, 5.0, 5.0);
  ASSERT_TRUE(cell);
  EXPECT_EQ(r.dem_filled[*cell], 1);
  EXPECT_NEAR(r.dem.values[*cell], 0.5, 0.05);
  EXPECT_EQ(r.dem_filled[*CellOf(r.dem, 1.0, 1.0)], 0);
}

TEST(TerrainPipeline, BadInputIsAnErrorOrAWarningNeverACrash) {
  core::MemoryLogger log;
  EXPECT_THROW(ComputeTerrain({}, FastOptions(), log), core::Error);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(ComputeTerrain({{nan, 0, 0}}, FastOptions(), log), core::Error);
  // NaN points are dropped with a warning.
  auto points = Surface(4.0, 0.1, 0.0, 1, [](double, double) { return 0.0; });
  points.emplace_back(nan, 1.0f, 1.0f);
  TerrainResult r = ComputeTerrain(points, FastOptions(), log);
  EXPECT_EQ(r.dropped_non_finite, 1u);
  EXPECT_TRUE(log.Contains("NaN"));
  // All points on one vertical plane: degenerate grids, finite figures.
  const auto wall = Surface(4.0, 0.1, 0.0, 1, [](double, double) { return 0.0; });
  std::vector<Eigen::Vector3f> vertical;
  for (const auto& p : wall) vertical.emplace_back(1.0f, p.x(), p.y());
  r = ComputeTerrain(vertical, FastOptions(), log);
  for (const LayerFigure& f : TerrainFigures(r)) EXPECT_TRUE(std::isfinite(f.value)) << f.key;
  // All points on one horizontal plane, without noise: all ground, flat and smooth.
  const auto level = Surface(4.0, 0.1, 0.0, 1, [](double, double) { return 2.0; });
  r = ComputeTerrain(level, FastOptions(), log);
  EXPECT_EQ(r.ground_points, r.points.size());
  EXPECT_GT(r.points.size(), level.size() / 2);
  EXPECT_NEAR(ValueAt(r.dem, 2.0, 2.0), 2.0, 1e-5);
  EXPECT_NEAR(ValueAt(r.slope_deg, 2.0, 2.0), 0.0, 1e-3);
  EXPECT_NEAR(ValueAt(r.roughness_m, 2.0, 2.0), 0.0, 1e-4);
  for (const LayerFigure& f : TerrainFigures(r)) EXPECT_TRUE(std::isfinite(f.value)) << f.key;
  // GSD 0 is an error; a GSD larger than the cloud a warning and one cell.
  TerrainOptions o = FastOptions();
  o.grid.gsd_m = 0.0;
  EXPECT_THROW(ComputeTerrain(points, o, log), core::Error);
  o.grid.gsd_m = 50.0;
  core::MemoryLogger log2;
  r = ComputeTerrain(points, o, log2);
  EXPECT_EQ(r.dem.cols * r.dem.rows, 1);
  EXPECT_TRUE(log2.Contains("larger than the cloud"));
  for (const LayerFigure& f : TerrainFigures(r)) EXPECT_TRUE(std::isfinite(f.value)) << f.key;
}

TEST(TerrainOutputs, WritesGeoTiffsPngsAndTheClassifiedPly) {
  std::vector<bool> is_box;
  const auto points = BoxOnPlane(6.0, 0.1, 2.0, 2.0, 1.0, 1.0, &is_box);
  const TerrainResult r = ComputeTerrain(points, FastOptions(), *core::NullLogger());
  const std::string dir = test::MakeTempDir("terrain_outputs");
  RasterCrs crs = UtmCrs(33, true);
  crs.offset = {500000.0, 5000000.0, 100.0};
  const LayerOutput out = WriteTerrainOutputs(r, TerrainOptions{}, crs, dir);
  for (const char* f :
       {"terrain_dem.tif", "terrain_dsm.tif", "terrain_slope.tif", "terrain_roughness.tif",
        "terrain_trav_fuzzy.tif", "terrain_trav_heuristic.tif", "terrain_dem_hillshade.png",
        "terrain_slope.png", "terrain_mesh.ply", "terrain_summary.json"})
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(dir) / f)) << f;
  const io::LabeledCloud ply = io::ReadLabeledPly(dir + "/terrain_classified.ply");
  ASSERT_EQ(ply.points.size(), r.points.size());
  EXPECT_NEAR(ply.points[0].x(), 500000.0 + r.points[0].x(), 0.1);
  for (std::size_t i = 0; i < ply.classes.size(); ++i)
    ASSERT_EQ(ply.classes[i], r.ground[i] ? 2 : 1);
  EXPECT_FALSE(out.figures.empty());
  // The GeoTIFF carries the CRS, the shifted origin and nodata.
  GDALAllRegister();
  GDALDataset* ds =
      static_cast<GDALDataset*>(GDALOpen((dir + "/terrain_dem.tif").c_str(), GA_ReadOnly));
  ASSERT_NE(ds, nullptr);
  OGRSpatialReference srs(ds->GetProjectionRef());
  EXPECT_STREQ(srs.GetAuthorityCode(nullptr), "32633");
  double gt[6];
  ds->GetGeoTransform(gt);
  EXPECT_NEAR(gt[0], 500000.0 + r.dem.min_x, 1e-6);
  int has_nodata = 0;
  EXPECT_EQ(ds->GetRasterBand(1)->GetNoDataValue(&has_nodata), -9999.0);
  EXPECT_TRUE(has_nodata);
  GDALClose(ds);
  // A local frame keeps its name inside the file (no side-car).
  WriteTerrainGeoTiff(dir + "/local.tif", r.dem, LocalCrs("test frame"), "dem", true);
  EXPECT_FALSE(std::filesystem::exists(dir + "/local.tif.aux.xml"));
  ds = static_cast<GDALDataset*>(GDALOpen((dir + "/local.tif").c_str(), GA_ReadOnly));
  ASSERT_NE(ds, nullptr);
  EXPECT_NE(std::string(ds->GetProjectionRef()).find("test frame"), std::string::npos)
      << ds->GetProjectionRef();
  EXPECT_STREQ(ds->GetMetadataItem("FIELDSLAM_FRAME"), "test frame");
  GDALClose(ds);
}

TEST(GroundMesh, CellsOnBothSidesOfTheOriginMeshAPlaneExactly) {
  // A tilted plane over [-1, 1) x [-1, 1): 16 cells of 0.5 m, half of them at negative indices
  // (their keys once shifted a negative value, undefined behaviour under UBSan).
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) {
      const float x = -1.0f + 0.05f * static_cast<float>(i) + 0.025f;
      const float y = -1.0f + 0.05f * static_cast<float>(j) + 0.025f;
      points.emplace_back(x, y, 0.2f * x + 0.1f * y);
    }
  }
  const std::vector<std::uint8_t> ground(points.size(), 1);
  const GroundMesh mesh = BuildGroundMesh(points, ground, 0.5);
  EXPECT_EQ(mesh.vertices.size(), 16u);
  EXPECT_FALSE(mesh.triangles.empty());
  EXPECT_GT(mesh.points_evaluated, 0u);
  EXPECT_LT(mesh.rmse_m, 1e-5);
}

}  // namespace
}  // namespace fieldslam::mappers::terrain
