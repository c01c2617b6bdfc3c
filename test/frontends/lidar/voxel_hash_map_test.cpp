#include "frontends/lidar/voxel_hash_map.hpp"

#include <gtest/gtest.h>

#include <random>

#include "frontends/lidar/voxel_downsample.hpp"

namespace fieldslam::frontends::lidar {
namespace {

std::vector<Eigen::Vector3d> RandomPoints(std::size_t n, double extent, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < n; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  return points;
}

TEST(VoxelHashMap, BoundsPointsPerVoxelAndSpacing) {
  VoxelHashMap map(1.0, 5);
  const auto points = RandomPoints(2000, 0.49, 1);  // All in the 8 voxels around the origin.
  std::vector<Eigen::Vector3d> accepted;
  map.AddPoints(points, &accepted);
  EXPECT_EQ(map.NumVoxels(), 8u);
  EXPECT_LE(map.NumPoints(), 40u);
  EXPECT_EQ(accepted.size(), map.NumPoints());
  const double min_d2 = 1.0 / 5.0;
  for (std::size_t i = 0; i < accepted.size(); ++i) {
    for (std::size_t j = i + 1; j < accepted.size(); ++j) {
      const bool same_voxel = (accepted[i].array().floor() == accepted[j].array().floor()).all();
      if (same_voxel) {
        EXPECT_GE((accepted[i] - accepted[j]).squaredNorm(), min_d2 - 1e-5);
      }
    }
  }
}

TEST(VoxelHashMap, ClosestNeighborIsExactWithinTheSearchRadius) {
  VoxelHashMap map(1.0, 20);
  const auto points = RandomPoints(3000, 5.0, 2);
  std::vector<Eigen::Vector3d> stored;
  map.AddPoints(points, &stored);
  const auto queries = RandomPoints(500, 5.0, 3);
  for (double radius : {0.3, 0.5, 0.9}) {
    for (const auto& q : queries) {
      double best = radius * radius;
      bool found = false;
      for (const auto& p : stored) {
        const double d2 = (p - q).squaredNorm();
        if (d2 < best) {
          best = d2;
          found = true;
        }
      }
      const Neighbor nn = map.ClosestNeighbor(q, radius);
      ASSERT_EQ(nn.found, found) << "radius " << radius;
      if (found) {
        EXPECT_NEAR(nn.distance2, best, 1e-5);
      }
    }
  }
}

TEST(VoxelHashMap, RemoveFarFromKeepsNearVoxelsAndStaysSearchable) {
  VoxelHashMap map(1.0, 20);
  map.AddPoints(RandomPoints(5000, 20.0, 4));
  const std::size_t before = map.NumVoxels();
  map.RemoveFarFrom(Eigen::Vector3d::Zero(), 10.0);
  EXPECT_LT(map.NumVoxels(), before);
  for (const auto& p : map.Points()) EXPECT_LT(p.norm(), 10.0 + 2.0);
  const auto kept = map.Points();
  ASSERT_FALSE(kept.empty());
  EXPECT_TRUE(map.ClosestNeighbor(kept.front(), 0.1).found);
  map.Clear();
  EXPECT_TRUE(map.Empty());
  EXPECT_FALSE(map.ClosestNeighbor(kept.front(), 0.1).found);
}

TEST(VoxelHashMap, LineRejectionDropsTheNormalOfARowNotOfAPatch) {
  // One ring's row across a voxel (along x), its range noise along the line of sight from a
  // sensor at (0.5, -10, 2): the PCA "plane" of the row is spanned by the row and that line of
  // sight, so without the test it counts as planar with a normal that belongs to the viewpoint.
  const Eigen::Vector3d sensor(0.5, -10.0, 2.0);
  std::vector<Eigen::Vector3d> row;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d p(0.1 + 0.2 * i, 0.5, 0.5);
    row.push_back(p + ((i % 2 == 0) ? 0.02 : -0.02) * (p - sensor).normalized());
  }
  // A patch of the ground (z = 0.5) seen from the same place, with the same noise.
  std::vector<Eigen::Vector3d> patch;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector3d p(0.1 + 0.25 * i, 0.1 + 0.25 * j, 0.5);
      patch.push_back(p + (((i + j) % 2 == 0) ? 0.01 : -0.01) * (p - sensor).normalized());
    }
  }
  const Eigen::Vector3d query(0.5, 0.5, 0.5);
  for (const double ratio : {0.0, 0.05}) {
    VoxelHashMap rows(1.0, 30), patches(1.0, 30);
    rows.SetLineRejection(ratio);
    patches.SetLineRejection(ratio);
    rows.AddPoints(row);
    patches.AddPoints(patch);
    const Neighbor r = rows.ClosestNeighbor(query, 1.0);
    const Neighbor p = patches.ClosestNeighbor(query, 1.0);
    ASSERT_TRUE(r.found && p.found);
    EXPECT_EQ(r.planar, ratio == 0.0) << "ratio " << ratio;
    ASSERT_TRUE(p.planar) << "ratio " << ratio;
    EXPECT_GT(std::abs(p.normal.z()), 0.99) << "ratio " << ratio;
  }
}

TEST(VoxelHashMap, RejectsBadParameters) {
  EXPECT_THROW(VoxelHashMap(0.0, 5), std::exception);
  EXPECT_THROW(VoxelHashMap(1.0, 0), std::exception);
}

TEST(VoxelDownsample, KeepsOnePointPerVoxel) {
  const auto points = RandomPoints(10000, 3.0, 5);
  const auto kept = VoxelDownsample(points, 1.0);
  EXPECT_LE(kept.size(), 216u);
  EXPECT_GT(kept.size(), 200u);
  EXPECT_EQ(kept.front(), points.front());
  EXPECT_EQ(VoxelDownsample(points, 0.0).size(), points.size());
}

}  // namespace
}  // namespace fieldslam::frontends::lidar
