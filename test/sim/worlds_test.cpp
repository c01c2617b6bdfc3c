// Worlds: the ground-truth layers describe the geometry the sensors see.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/geodesy.hpp"
#include "sim/scene.hpp"

namespace fieldslam::sim {
namespace {

const core::LocalEnuFrame kEnu(core::Geodetic{38.57, -7.91, 180.0});

std::vector<std::vector<double>> Rows(const std::string& csv, std::size_t skip_cols = 0) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::istringstream ls(line);
    std::string cell;
    std::size_t c = 0;
    while (std::getline(ls, cell, ',')) {
      if (c++ >= skip_cols) r.push_back(std::atof(cell.c_str()));
    }
    rows.push_back(r);
  }
  return rows;
}

const std::string& Layer(const Scene& s, const std::string& name) {
  for (const auto& l : s.layers) {
    if (l.relative_path == name) return l.content;
  }
  static const std::string empty;
  ADD_FAILURE() << "no layer " << name;
  return empty;
}

/// A 150 m canal with neither bushes nor floating objects: banks, water and ground only.
Scene BareCanal() {
  SimOptions o;
  o.canal.length_m = 150.0;
  o.canal.bushes_per_100m = 0.0;
  o.canal.floating_objects_per_100m = 0.0;
  return BuildCanalScene(o, kEnu);
}

TEST(CanalWorld, ProfileWidthIsTheWaterSeenAcrossTheCanal) {
  const Scene s = BareCanal();
  // chainage, x, y, heading, width, height, level, wet
  for (const auto& r : Rows(Layer(s, "canal_profile.csv"))) {
    if (r[0] < 10 || r[0] > 140 || std::fmod(r[0], 10.0) != 0.0) continue;
    const Eigen::Vector2d left(-std::sin(r[3]), std::cos(r[3]));
    const Eigen::Vector3d c(r[1], r[2], 0.0);
    // Walk across at the water level: the water class spans the width.
    double first = 1e9, last = -1e9;
    for (double d = -r[4]; d <= r[4]; d += 0.02) {
      const Eigen::Vector3d p = c + d * Eigen::Vector3d(left.x(), left.y(), 0);
      if (s.world->ClassAt(p.x(), p.y()) == kClassWater) {
        first = std::min(first, d);
        last = std::max(last, d);
      }
    }
    EXPECT_NEAR(last - first, r[4], 0.25) << "chainage " << r[0];
    // The bank top is r[5] above the water.
    const double d_top = 0.5 * r[4] + r[5] / std::tan(40.0 * M_PI / 180.0) + 2.0;
    const Eigen::Vector3d top = c + d_top * Eigen::Vector3d(left.x(), left.y(), 0);
    EXPECT_NEAR(s.world->HeightAt(top.x(), top.y()), r[5], 0.2) << "chainage " << r[0];
  }
}

TEST(CanalWorld, TerrainHitsLieOnTheSurfaceAtTheFirstCrossing) {
  // Rays from a UAV 2.5 m above the water fanned over the banks: a terrain hit must be on the
  // heightfield (within 1 mm) at the ray's first crossing, found independently by a dense march.
  // Plain regula falsi used to return the cell's exit: hits up to a cell behind the surface
  // (here 0.145 m along the ray, 0.166 m vertically; 3.2 cm RMS vertically on the banks).
  const Scene s = BareCanal();
  const Eigen::Vector3d origin(60.0, 0.0, 2.5);
  double worst_dz = 0.0, worst_dt = 0.0;
  int hits = 0;
  for (int a = 0; a < 360; a += 3) {
    for (int e = -30; e <= 10; e += 4) {
      const double az = a * M_PI / 180.0, el = e * M_PI / 180.0;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
      Hit hit;
      if (!s.world->Raycast(origin, d, 60.0, &hit) || hit.cls == kClassWater) continue;
      ++hits;
      const Eigen::Vector3d& q = hit.point;
      worst_dz = std::max(worst_dz, std::abs(q.z() - s.world->HeightAt(q.x(), q.y())));
      double t = 0.0;
      while (t < 60.0) {
        const Eigen::Vector3d p = origin + t * d;
        if (p.z() <= s.world->HeightAt(p.x(), p.y())) break;
        t += 1e-4;
      }
      worst_dt = std::max(worst_dt, std::abs(hit.t - t));
    }
  }
  ASSERT_GT(hits, 500);
  EXPECT_LT(worst_dz, 1e-3);
  EXPECT_LT(worst_dt, 5e-4);
}

TEST(ForestWorld, TreesAreWhereTheListSays) {
  SimOptions o;
  o.world = "forest";
  const Scene s = BuildForestScene(o, kEnu);
  const auto trees = Rows(Layer(s, "trees.csv"));  // id, x, y, z, dbh, h, crown r, crown base
  ASSERT_GT(trees.size(), 100u);
  for (std::size_t i = 0; i < trees.size(); i += 10) {
    const auto& t = trees[i];
    // A horizontal ray at 1.3 m towards the trunk hits its surface at distance 2 - dbh/2.
    const Eigen::Vector3d from(t[1] - 2.0, t[2], t[3] + 1.3);
    Hit hit;
    ASSERT_TRUE(s.world->Raycast(from, Eigen::Vector3d::UnitX(), 10.0, &hit));
    if (hit.cls != kClassTrunk) continue;        // something in between (another tree, fuel)
    EXPECT_NEAR(hit.t, 2.0 - 0.5 * t[4], 2e-4);  // CSV has 4 decimals
  }
  EXPECT_GT(s.world->CanopyCover(trees[0][1], trees[0][2]), 0.5);
}

TEST(FieldWorld, PlantsFollowTheRowsAndTheirHeights) {
  SimOptions o;
  o.world = "field";
  o.field.rows = 3;
  o.field.row_length_m = 5.0;
  o.field.weeds_per_m2 = 0.0;
  const Scene s = BuildFieldScene(o, kEnu);
  const auto plants = Rows(Layer(s, "plants.csv"), 2);  // row, x, y, z, h, r (after id, type)
  EXPECT_EQ(plants.size(), 3u * 36u);
  for (const auto& p : plants) {
    EXPECT_NEAR(p[2], p[0] * 0.75, 0.1);
    Hit hit;
    ASSERT_TRUE(
        s.world->Raycast(Eigen::Vector3d(p[1], p[2], 2.0), -Eigen::Vector3d::UnitZ(), 5.0, &hit));
    EXPECT_EQ(hit.cls, kClassCrop);
    EXPECT_NEAR(hit.point.z(), p[3] + p[4], 1e-3);
  }
}

}  // namespace
}  // namespace fieldslam::sim
