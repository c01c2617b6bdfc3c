// The terrain layer on real clouds (../shared/data/terrain, SOURCE.md there), with the shipped
// configs: the CSF repository's airborne sample (configs/terrain_airborne.yaml) and a
// terrestrial scan of a pine plot (configs/terrain_forest_tls.yaml).
//   - the DEM lies below every non-ground point (within the class threshold);
//   - the forest plot's ground points lie within 0.13 m RMSE of the ground mesh (the orchard
//     paper's 13 cm); the airborne sample's figures stay where they were measured.
#include <gtest/gtest.h>

#include <cmath>

#include "core/config.hpp"
#include "io/point_cloud_io.hpp"
#include "mappers/terrain/terrain_grid.hpp"
#include "mappers/terrain/terrain_pipeline.hpp"
#include "test/support/data.hpp"

namespace fieldslam::mappers::terrain {
namespace {

TerrainResult RunOnShared(const std::string& cloud, const std::string& config) {
  const TerrainOptions o = core::LoadConfigSection<TerrainOptions>(
      std::string(FIELDSLAM_TEST_SOURCE_DIR) + "/../configs/" + config, "terrain");
  const io::PointCloudReadResult read = io::ReadPointCloud(test::SharedDataPath(cloud));
  std::vector<Eigen::Vector3f> points;
  for (const auto& p : read.scan.points) points.push_back(p.position);
  return ComputeTerrain(points, o, *core::NullLogger());
}

/// Fraction of non-ground points more than `tolerance` below the DEM under them.
double FractionBelowDem(const TerrainResult& r, double tolerance) {
  std::size_t n = 0, below = 0;
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    if (r.ground[i]) continue;
    const float z = ValueAt(r.dem, r.points[i].x(), r.points[i].y());
    if (!std::isfinite(z)) continue;
    ++n;
    below += r.points[i].z() < z - tolerance ? 1 : 0;
  }
  return n > 0 ? static_cast<double>(below) / static_cast<double>(n) : 0.0;
}

TEST(TerrainRealData, AirborneSampleGroundAndDem) {
  FIELDSLAM_REQUIRE_SHARED_DATA("terrain/csf_sample.ply");
  const TerrainResult r = RunOnShared("terrain/csf_sample.ply", "terrain_airborne.yaml");
  EXPECT_NEAR(r.GroundFraction(), 0.43, 0.03);
  EXPECT_NEAR(r.dem.cols * r.dem.cell_m, 236.0, 2.0);
  EXPECT_NEAR(r.dem.rows * r.dem.cell_m, 245.0, 2.0);
  EXPECT_LT(r.mesh.rmse_m, 0.15);
  // Non-ground points below the DEM (cell means of ground points over 1 m cells on slopes):
  // at most 0.5 % of them more than the 0.5 m class threshold down.
  EXPECT_LT(FractionBelowDem(r, 0.5), 0.005);
}

TEST(TerrainRealData, ForestPlotMeshFitAsTheOrchardPaper) {
  FIELDSLAM_REQUIRE_SHARED_DATA("terrain/forest_plot/LPine1_demo.ply");
  const TerrainResult r =
      RunOnShared("terrain/forest_plot/LPine1_demo.ply", "terrain_forest_tls.yaml");
  EXPECT_GT(r.ground_points, 5000u);
  EXPECT_LE(r.mesh.rmse_m, 0.13);
  EXPECT_LE(r.mesh.mae_m, 0.10);
  EXPECT_LT(FractionBelowDem(r, 0.3), 0.001);
}

}  // namespace
}  // namespace fieldslam::mappers::terrain
