#include "frontends/lidar/registration.hpp"

#include <gtest/gtest.h>

#include "frontends/lidar/relocalizer.hpp"
#include "frontends/lidar/voxel_downsample.hpp"
#include "test/frontends/lidar/lidar_test_support.hpp"

namespace fieldslam::frontends::lidar {
namespace {

using testing::Pose;
using testing::Positions;
using testing::RotationErrorDeg;
using testing::SimulateScan;
using testing::TranslationError;

// A map of `scene` seen from `T_world_map` (map frame = that sensor frame).
VoxelHashMap MapFrom(const testing::Scene& scene, const core::SE3& T_world_map) {
  VoxelHashMap map(1.0, 20);
  map.AddPoints(VoxelDownsample(Positions(SimulateScan(scene, T_world_map, {}, 0)), 0.5));
  return map;
}

TEST(AlignPointsToMap, RecoversASyntheticMotion) {
  const testing::Scene scene = testing::Courtyard();
  const core::SE3 T_world_map = Pose(0, 0, 0);
  const core::SE3 T_world_scan = Pose(0.6, -0.3, 6.0);
  const VoxelHashMap map = MapFrom(scene, T_world_map);
  const auto source = VoxelDownsample(Positions(SimulateScan(scene, T_world_scan, {}, 0)), 1.5);
  const RegistrationResult result = AlignPointsToMap(source, map, core::SE3(), {2.0, 0.7}, {});
  const core::SE3 truth = T_world_map.Inverse() * T_world_scan;
  EXPECT_TRUE(result.converged);
  EXPECT_LT(TranslationError(result.T_target_source, truth), 0.03);
  EXPECT_LT(RotationErrorDeg(result.T_target_source, truth), 0.1);
  EXPECT_GT(result.inlier_ratio, 0.4);  // Planar matches only (the rest is not used).
  EXPECT_EQ(result.num_source, source.size());
}

TEST(AlignPointsToMap, EmptyMapReturnsTheGuess) {
  const VoxelHashMap map(1.0, 20);
  const core::SE3 guess = Pose(1, 2, 3);
  const RegistrationResult result = AlignPointsToMap({{1, 2, 3}}, map, guess, {}, {});
  EXPECT_FALSE(result.converged);
  EXPECT_EQ(result.iterations, 0);
  EXPECT_LT(TranslationError(result.T_target_source, guess), 1e-12);
}

TEST(AlignPointsToMap, PlaneMatchesFartherThanTheLimitAreNotUsed) {
  // A planar floor patch 0.4 m x 0.4 m; source points on the same plane up to 2 m beyond it.
  VoxelHashMap map(1.0, 100);
  std::vector<Eigen::Vector3d> floor;
  for (int i = 0; i <= 8; ++i) {
    for (int j = 0; j <= 8; ++j) floor.emplace_back(0.05 * i, 0.05 * j, 0.0);
  }
  map.AddPoints(floor);
  std::vector<Eigen::Vector3d> source;
  for (int i = 0; i < 20; ++i) source.emplace_back(0.1 * i, 0.2, 0.01);
  const IcpRadii radii{3.0, 1.0};
  RegistrationOptions all;
  all.max_iterations = 1;
  RegistrationOptions near = all;
  near.max_plane_match_m = 0.25;
  const RegistrationResult a = AlignPointsToMap(source, map, core::SE3(), radii, all);
  const RegistrationResult b = AlignPointsToMap(source, map, core::SE3(), radii, near);
  EXPECT_EQ(a.inliers, source.size());
  // Within 0.25 m of the patch (x up to 0.4 + 0.25): 7 of the 20 points.
  EXPECT_EQ(b.inliers, 7u);
  RegistrationResult info_all = a, info_near = b;
  info_all.T_target_source = info_near.T_target_source = core::SE3();
  ComputeInformation(source, map, radii, all, &info_all);
  ComputeInformation(source, map, radii, near, &info_near);
  // Only the matches kept carry information: less of it, on the same plane (z and tilts).
  EXPECT_LT(info_near.hessian(2, 2), info_all.hessian(2, 2));
  EXPECT_GT(info_near.hessian(2, 2), 0.0);
}

TEST(ComputeInformation, FlagsTheCorridorAxisAndNothingInTheCourtyard) {
  for (const bool corridor : {true, false}) {
    const testing::Scene scene = corridor ? testing::Corridor() : testing::Courtyard();
    const core::SE3 T_world_map = Pose(0, 0, 0);
    const core::SE3 T_world_scan = Pose(0.5, 0.1, 0.0);
    const VoxelHashMap map = MapFrom(scene, T_world_map);
    const auto source = VoxelDownsample(Positions(SimulateScan(scene, T_world_scan, {}, 0)), 1.0);
    RegistrationResult result;
    result.T_target_source = T_world_map.Inverse() * T_world_scan;
    ComputeInformation(source, map, {0.5, 0.3}, {}, &result);
    const DegeneracyReport& d = result.degeneracy;
    EXPECT_TRUE(result.hessian.isApprox(result.hessian.transpose()));
    if (corridor) {
      EXPECT_TRUE(d.degenerate);
      EXPECT_FALSE(d.translation_well_constrained[0]);  // Ascending: the weakest first.
      EXPECT_GT(std::abs(d.translation_directions.col(0).x()), 0.99);  // Along the corridor.
      EXPECT_TRUE(d.translation_well_constrained[1]);
      EXPECT_TRUE(d.rotation_well_constrained[0]);
    } else {
      EXPECT_FALSE(d.degenerate) << d.translation_eigenvalues.transpose() << " | "
                                 << d.rotation_eigenvalues.transpose();
    }
    std::cout << (corridor ? "corridor" : "courtyard") << ": translation fractions "
              << d.translation_eigenvalues.transpose() << ", rotation fractions "
              << d.rotation_eigenvalues.transpose() << "\n";
  }
}

TEST(Relocalize, FindsA45DegreeYawFromTheIdentity) {
  const testing::Scene scene = testing::Courtyard();
  const core::SE3 T_world_map = Pose(0, 0, 0);
  const core::SE3 T_world_scan = Pose(0.8, 0.4, 45.0);
  const VoxelHashMap map = MapFrom(scene, T_world_map);
  const auto source = VoxelDownsample(Positions(SimulateScan(scene, T_world_scan, {}, 0)), 1.5);
  const core::SE3 truth = T_world_map.Inverse() * T_world_scan;
  const RegistrationResult naive = AlignPointsToMap(source, map, core::SE3(), {1.5, 0.5}, {});
  const RelocalizationResult found = Relocalize(source, map, core::SE3(), {}, {});
  std::cout << "45 deg from identity: plain ICP error "
            << RotationErrorDeg(naive.T_target_source, truth) << " deg, relocalized "
            << RotationErrorDeg(found.T_map_scan, truth) << " deg after " << found.hypotheses
            << " hypotheses, inlier ratio " << found.fit.inlier_ratio << "\n";
  EXPECT_LT(RotationErrorDeg(found.T_map_scan, truth), 0.5);
  EXPECT_LT(TranslationError(found.T_map_scan, truth), 0.1);
  EXPECT_GT(found.fit.inlier_ratio, 0.8);
}

}  // namespace
}  // namespace fieldslam::frontends::lidar
