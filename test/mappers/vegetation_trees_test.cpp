// mappers/vegetation/tree_pipeline.hpp, tree_density.hpp, tree_outputs.hpp: a synthetic stand
// (sloped ground, stems seen whole or from one side, overlapping crowns) through the terrain
// layer and the tree stage; the density's integral and Scott's rule; bad input (no ground, a
// single cluster of everything, a plot with no trees) gives a clear status and empty files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/logger.hpp"
#include "mappers/terrain/terrain_pipeline.hpp"
#include "mappers/vegetation/tree_density.hpp"
#include "mappers/vegetation/tree_outputs.hpp"
#include "mappers/vegetation/tree_pipeline.hpp"

namespace fieldslam::mappers::vegetation {
namespace {

struct TrueTree {
  Eigen::Vector2d xy;
  double dbh, height, crown_r;
};

double Ground(double x, double y) { return 0.03 * x - 0.02 * y; }

std::vector<Eigen::Vector3f> GroundPoints(double size, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 0.01);
  std::vector<Eigen::Vector3f> pts;
  for (double x = 0; x <= size; x += 0.1)
    for (double y = 0; y <= size; y += 0.1) pts.emplace_back(x, y, Ground(x, y) + n(rng));
  return pts;
}

/// Stem surface up to mid-crown (all around, or the half facing `sensor`) and crown ellipsoid.
void AddTree(const TrueTree& t, bool whole, const Eigen::Vector2d& sensor,
             std::vector<Eigen::Vector3f>& pts, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 0.005);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double z0 = Ground(t.xy.x(), t.xy.y()), crown_base = 0.45 * t.height;
  const double facing = std::atan2(sensor.y() - t.xy.y(), sensor.x() - t.xy.x());
  const double r = 0.5 * t.dbh;
  const int around = static_cast<int>(2 * M_PI * r / 0.02);
  for (double z = z0 - 0.1; z < z0 + 0.5 * (crown_base + t.height); z += 0.04)
    for (int k = 0; k < around; ++k) {
      const double a = 2 * M_PI * k / around;
      if (!whole && std::cos(a - facing) < 0.0) continue;
      const double rr = r + n(rng);
      pts.emplace_back(t.xy.x() + rr * std::cos(a), t.xy.y() + rr * std::sin(a), z);
    }
  // Foliage: a 0.6 m shell under the crown ellipsoid's surface, about 60 points per m^3.
  const double cz = z0 + 0.5 * (crown_base + t.height), hz = 0.5 * (t.height - crown_base);
  const int foliage = static_cast<int>(60.0 * 4.0 * M_PI * t.crown_r * t.crown_r * 0.6);
  for (int k = 0; k < foliage; ++k) {
    const double phi = 2 * M_PI * u(rng), c = 2 * u(rng) - 1, s = std::sqrt(1 - c * c);
    const double depth = 1.0 - 0.6 * u(rng) / t.crown_r;
    pts.emplace_back(t.xy.x() + depth * t.crown_r * s * std::cos(phi),
                     t.xy.y() + depth * t.crown_r * s * std::sin(phi), cz + depth * hz * c);
  }
}

struct Stand {
  std::vector<Eigen::Vector3f> points;
  std::vector<TrueTree> trees;
};

Stand MakeStand(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Stand s;
  s.points = GroundPoints(24.0, rng);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      TrueTree t;
      t.xy = Eigen::Vector2d(4.0 + 7.5 * i + u(rng), 4.0 + 7.5 * j + u(rng));
      t.dbh = 0.15 + 0.3 * u(rng);
      t.height = 8.0 + 6.0 * u(rng);
      t.crown_r = 2.5 + 2.0 * u(rng);  // neighbours' crowns overlap
      AddTree(t, (i + j) % 2 == 0, {12.0, 12.0}, s.points, rng);
      s.trees.push_back(t);
    }
  return s;
}

terrain::TerrainOptions FastTerrain() {
  terrain::TerrainOptions o;
  o.grid.gsd_m = 0.25;
  o.csf.class_threshold = 0.2;
  return o;
}

class VegetationTreesStand : public ::testing::TestWithParam<int> {};

TEST_P(VegetationTreesStand, EveryTreeWithItsStemDbhHeightAndCrown) {
  const Stand s = MakeStand(static_cast<std::uint64_t>(GetParam()));
  const terrain::TerrainResult ground =
      terrain::ComputeTerrain(s.points, FastTerrain(), *core::NullLogger());
  const TreeResult r = DetectTrees(ground, TreeOptions{}, *core::NullLogger());
  ASSERT_EQ(r.status, TreeStatus::kOk) << r.message;
  ASSERT_EQ(r.trees.size(), s.trees.size());
  std::vector<int> match(s.trees.size(), -1);
  for (std::size_t k = 0; k < s.trees.size(); ++k) {
    const TrueTree& t = s.trees[k];
    for (const Tree& d : r.trees)
      if ((d.stem - t.xy).norm() < 0.05) match[k] = d.id;
    ASSERT_GE(match[k], 1) << "tree " << k << " at " << t.xy.transpose();
    const Tree& d = r.trees[static_cast<std::size_t>(match[k] - 1)];
    EXPECT_NEAR(d.dbh_m, t.dbh, 0.01) << k;
    EXPECT_NEAR(d.height_m, t.height, 0.5) << k;  // a taller neighbour's crown may overhang
    EXPECT_NEAR(d.crown_radius_m, t.crown_r, 0.5) << k;
    EXPECT_NEAR(d.z_base_m, Ground(t.xy.x(), t.xy.y()), 0.1) << k;
  }
  // Crown points go to their own tree (overlapping crowns split by the growing fronts).
  std::size_t own = 0, crown = 0;
  for (std::size_t i = 0; i < r.vegetation.size(); ++i) {
    if (r.height[i] < 4.0) continue;
    std::size_t nearest = 0;
    for (std::size_t k = 1; k < s.trees.size(); ++k)
      if ((r.vegetation[i].head<2>().cast<double>() - s.trees[k].xy).norm() <
          (r.vegetation[i].head<2>().cast<double>() - s.trees[nearest].xy).norm())
        nearest = k;
    ++crown;
    own += r.instance[i] == match[nearest];
  }
  EXPECT_GT(static_cast<double>(own) / static_cast<double>(crown), 0.9);
}
INSTANTIATE_TEST_SUITE_P(Seeds, VegetationTreesStand, ::testing::Values(1, 2, 3));

TEST(VegetationTreesDensity, IntegratesToTheTreesAndUsesScottsRule) {
  std::vector<Eigen::Vector2d> trees = {{40, 50}, {45, 52}, {50, 47}, {55, 55}, {60, 50}};
  io::GridRaster grid;
  grid.cols = grid.rows = 200;
  grid.cell_m = 0.5;
  grid.min_x = 0;
  grid.max_y = 100;
  const TreeDensity d = KernelDensity(trees, grid, DensityOptions{0.0, 0.0, 0.5});
  double sum = 0;
  for (const float v : d.raster.values) sum += v * 0.25 / 1e4;
  EXPECT_NEAR(sum, 5.0, 0.01);
  double mx = 0, sx = 0;
  for (const auto& t : trees) mx += t.x() / 5;
  for (const auto& t : trees) sx += (t.x() - mx) * (t.x() - mx) / 4;
  EXPECT_NEAR(d.bandwidth_x_m, std::sqrt(sx) * std::pow(5.0, -1.0 / 6.0), 1e-9);
  const TreeDensity fixed = KernelDensity(trees, grid, DensityOptions{3.0, 0.0, 0.5});
  EXPECT_DOUBLE_EQ(fixed.bandwidth_y_m, 3.0);
  // One tree: Scott's rule has no spread, the floor applies.
  EXPECT_DOUBLE_EQ(KernelDensity({{50, 50}}, grid, DensityOptions{}).bandwidth_x_m, 2.0);
}

std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes the outputs of `r` and checks they exist and say why they are empty.
void ExpectEmptyOutputs(const TreeResult& r, const terrain::TerrainResult& ground,
                        const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("fieldslam_veg_" + name);
  std::filesystem::create_directories(dir);
  const LayerOutput out = WriteTreeOutputs(dir.string(), r, ground, terrain::LocalCrs("test"));
  EXPECT_EQ(ReadAll(dir / "trees.csv").find('\n') + 1, ReadAll(dir / "trees.csv").size());
  const std::string geojson = ReadAll(dir / "trees.geojson");
  EXPECT_NE(geojson.find("\"features\": []"), std::string::npos) << geojson;
  EXPECT_NE(geojson.find(r.message), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "vegetation_instances.ply"));
  std::filesystem::remove_all(dir);
}

TEST(VegetationTreesBadInput, PlotWithNoTrees) {
  std::mt19937_64 rng(4);
  const terrain::TerrainResult ground =
      terrain::ComputeTerrain(GroundPoints(20.0, rng), FastTerrain(), *core::NullLogger());
  const TreeResult r = DetectTrees(ground, TreeOptions{}, *core::NullLogger());
  EXPECT_EQ(r.status, TreeStatus::kNoVegetation);
  EXPECT_TRUE(r.trees.empty());
  EXPECT_NE(r.message.find("no vegetation"), std::string::npos) << r.message;
  ExpectEmptyOutputs(r, ground, "no_trees");
}

TEST(VegetationTreesBadInput, SingleClusterOfEverything) {
  // A solid 8 x 8 x 3 m block (a building, a hedge, a merged scan) on the ground.
  std::mt19937_64 rng(5);
  std::vector<Eigen::Vector3f> pts = GroundPoints(20.0, rng);
  for (double x = 6; x <= 14; x += 0.05)
    for (double z = 0.0; z <= 3.0; z += 0.05)
      for (double y : {6.0, 14.0}) {
        pts.emplace_back(x, y, Ground(x, y) + z);
        pts.emplace_back(y, x, Ground(y, x) + z);
      }
  const terrain::TerrainResult ground =
      terrain::ComputeTerrain(pts, FastTerrain(), *core::NullLogger());
  const TreeResult r = DetectTrees(ground, TreeOptions{}, *core::NullLogger());
  EXPECT_EQ(r.status, TreeStatus::kNoStems);
  EXPECT_TRUE(r.trees.empty());
  EXPECT_NE(r.message.find("one cluster"), std::string::npos) << r.message;
  ExpectEmptyOutputs(r, ground, "one_cluster");
}

TEST(VegetationTreesBadInput, NoGroundFound) {
  // A terrain result whose classification found no ground (a cloud with its floor cut).
  std::mt19937_64 rng(6);
  terrain::TerrainResult ground =
      terrain::ComputeTerrain(GroundPoints(10.0, rng), FastTerrain(), *core::NullLogger());
  std::fill(ground.ground.begin(), ground.ground.end(), 0);
  ground.ground_points = 0;
  std::fill(ground.dem.values.begin(), ground.dem.values.end(), std::nanf(""));
  const TreeResult r = DetectTrees(ground, TreeOptions{}, *core::NullLogger());
  EXPECT_EQ(r.status, TreeStatus::kNoGround);
  EXPECT_NE(r.message.find("no ground found"), std::string::npos) << r.message;
  ExpectEmptyOutputs(r, ground, "no_ground");
}

}  // namespace
}  // namespace fieldslam::mappers::vegetation
