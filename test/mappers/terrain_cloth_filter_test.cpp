// mappers/terrain/cloth_filter.hpp and outlier_filter.hpp: the Cloth Simulation Filter's
// invariants (a flat plane is all ground, a box on a plane is not, the threshold moves the split
// monotonically, a slope stays ground) and the outlier filter's.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "mappers/terrain/cloth_filter.hpp"
#include "mappers/terrain/outlier_filter.hpp"
#include "terrain_scenes.hpp"

namespace fieldslam::mappers::terrain {
namespace {

using test::terrain::BoxOnPlane;
using test::terrain::Surface;

std::size_t Count(const std::vector<std::uint8_t>& v) {
  std::size_t n = 0;
  for (const auto x : v) n += x;
  return n;
}

TEST(TerrainClothFilter, FlatPlaneIsAllGround) {
  const auto points = Surface(20.0, 0.2, 0.02, 1, [](double, double) { return 3.0; });
  const CsfResult r = ClothSimulationFilter(points, CsfOptions{});
  EXPECT_EQ(r.ground_points, points.size());
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.cloth.HeightAt(10.0, 10.0), 3.0, 0.1);
}

TEST(TerrainClothFilter, BoxOnPlaneIsNotGround) {
  std::vector<bool> is_box;
  const auto points = BoxOnPlane(20.0, 0.2, 8.0, 8.0, 3.0, 2.0, &is_box);
  const CsfResult r = ClothSimulationFilter(points, CsfOptions{});
  std::size_t box_ground = 0, plane_ground = 0, plane = 0, high_box = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (is_box[i] && points[i].z() > 0.6) {
      ++high_box;
      box_ground += r.ground[i];
    } else if (!is_box[i]) {
      ++plane;
      plane_ground += r.ground[i];
    }
  }
  EXPECT_EQ(box_ground, 0u) << "of " << high_box << " box points above 0.6 m";
  EXPECT_GE(static_cast<double>(plane_ground), 0.99 * static_cast<double>(plane));
}

TEST(TerrainClothFilter, ThresholdMovesTheSplitMonotonically) {
  std::vector<bool> is_box;
  auto points = BoxOnPlane(20.0, 0.25, 5.0, 5.0, 4.0, 2.5, &is_box);
  const auto bumps = Surface(20.0, 0.5, 0.3, 7,
                             [](double x, double y) { return 0.5 * std::sin(x) * std::cos(y); });
  points.insert(points.end(), bumps.begin(), bumps.end());
  CsfOptions o;
  std::size_t previous = 0;
  for (const double threshold : {0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 10.0}) {
    o.class_threshold = threshold;
    const CsfResult r = ClothSimulationFilter(points, o);
    EXPECT_GE(r.ground_points, previous) << "threshold " << threshold;
    EXPECT_EQ(Count(ClassifyAgainstCloth(points, r.cloth, threshold)), r.ground_points);
    previous = r.ground_points;
  }
  EXPECT_EQ(previous, points.size());  // 10 m covers the 2.5 m box and the noise
}

TEST(TerrainClothFilter, GentleSlopeStaysGroundWithSlopeSmoothing) {
  const auto points = Surface(30.0, 0.25, 0.01, 3, [](double x, double) { return 0.3 * x; });
  CsfOptions o;
  o.rigidness = 1;
  const CsfResult r = ClothSimulationFilter(points, o);
  EXPECT_GE(static_cast<double>(r.ground_points), 0.99 * static_cast<double>(points.size()));
}

TEST(TerrainClothFilter, RejectsBadOptionsAndTakesEmptyClouds) {
  CsfOptions o;
  o.cloth_resolution = 0.0;
  EXPECT_THROW(ClothSimulationFilter({{0, 0, 0}}, o), core::Error);
  o = CsfOptions{};
  o.rigidness = 4;
  EXPECT_THROW(ClothSimulationFilter({{0, 0, 0}}, o), core::Error);
  EXPECT_EQ(ClothSimulationFilter({}, CsfOptions{}).ground_points, 0u);
  const CsfResult one = ClothSimulationFilter({{1, 2, 3}}, CsfOptions{});
  EXPECT_EQ(one.ground_points, 1u);
}

TEST(TerrainOutlierFilter, RemovesIsolatedPointsOnly) {
  auto points = Surface(10.0, 0.1, 0.0, 1, [](double, double) { return 0.0; });
  const std::size_t n = points.size();
  points.emplace_back(5.0f, 5.0f, 30.0f);
  points.emplace_back(-20.0f, 3.0f, 0.0f);
  const SorResult r = StatisticalOutlierRemoval(points, SorOptions{});
  EXPECT_EQ(r.outliers, 2u);
  EXPECT_EQ(r.keep[n], 0);
  EXPECT_EQ(r.keep[n + 1], 0);
  SorOptions off;
  off.enabled = false;
  EXPECT_EQ(StatisticalOutlierRemoval(points, off).outliers, 0u);
  EXPECT_EQ(StatisticalOutlierRemoval({{0, 0, 0}}, SorOptions{}).outliers, 0u);
}

}  // namespace
}  // namespace fieldslam::mappers::terrain
