// mappers/terrain/terrain_mapper.hpp: keyframe data placed with the newest pose revisions (a
// revision moves the DEM with it), registered as `terrain`, georeferenced runs in UTM.
#include "mappers/terrain/terrain_mapper.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include "mappers/mapper_registry.hpp"
#include "mappers/terrain/terrain_grid.hpp"
#include "terrain_scenes.hpp"
#include "test/support/data.hpp"

namespace fieldslam::mappers::terrain {
namespace {

core::KeyframeData Keyframe(std::int64_t id, double x0) {
  // Ground 2 m below the body, 8 x 8 m around it.
  auto pts = test::terrain::Surface(8.0, 0.1, 0.0, 1, [](double, double) { return -2.0; });
  for (auto& p : pts) p.x() += static_cast<float>(x0) - 4.0f, p.y() -= 4.0f;
  core::KeyframeData d;
  d.keyframe_id = id;
  d.points_body = std::make_shared<const std::vector<Eigen::Vector3f>>(pts);
  return d;
}

core::KeyframePose Pose(std::int64_t id, const Eigen::Vector3d& t, int revision) {
  core::KeyframePose p;
  p.id = id;
  p.T_world_body = core::SE3(Eigen::Quaterniond::Identity(), t);
  p.revision = revision;
  return p;
}

TEST(TerrainMapper, RevisionsRePlaceTheTerrain) {
  TerrainOptions o;
  o.grid.gsd_m = 0.25;
  TerrainMapper mapper(o, core::NullLogger());
  mapper.AddKeyframeData(Keyframe(0, 0.0));
  mapper.AddKeyframeData(Keyframe(1, 0.0));
  mapper.UpdatePoses({Pose(0, {0, 0, 10}, 0), Pose(1, {4, 0, 10}, 0)});
  LayerContext ctx;
  ctx.out_dir = test::MakeTempDir("terrain_mapper");
  TerrainResult r = mapper.Compute(mapper.Place(ctx));
  PlacedCloud placed = mapper.Place(ctx);
  EXPECT_EQ(placed.keyframes, 2u);
  const Eigen::Vector3d o0 = placed.crs.offset;
  EXPECT_NEAR(ValueAt(r.dem, 2.0 - o0.x(), 0.0 - o0.y()) + o0.z(), 8.0, 1e-3);
  // A correction lifts both keyframes by 1 m: the terrain follows, nothing is smeared.
  mapper.UpdatePoses({Pose(0, {0, 0, 11}, 1), Pose(1, {4, 0, 11}, 1)});
  placed = mapper.Place(ctx);
  r = mapper.Compute(placed);
  const Eigen::Vector3d o1 = placed.crs.offset;
  EXPECT_NEAR(ValueAt(r.dem, 2.0 - o1.x(), 0.0 - o1.y()) + o1.z(), 9.0, 1e-3);
  EXPECT_NEAR(ValueAt(r.roughness_m, 2.0 - o1.x(), 0.0 - o1.y()), 0.0, 1e-3);
  const LayerOutput out = mapper.WriteLayers(ctx);
  EXPECT_TRUE(std::filesystem::exists(ctx.out_dir + "/terrain_dem.tif"));
  EXPECT_FALSE(out.figures.empty());
}

TEST(TerrainMapper, GeoreferencedRunsAreInUtmAndTheModuleIsRegistered) {
  TerrainMapper mapper(TerrainOptions{}, core::NullLogger());
  mapper.AddKeyframeData(Keyframe(0, 0.0));
  mapper.UpdatePoses({Pose(0, {0, 0, 10}, 0)});
  LayerContext ctx;
  ctx.geo_origin = core::Geodetic{48.0, 11.0, 500.0};
  const PlacedCloud placed = mapper.Place(ctx);
  EXPECT_EQ(placed.crs.epsg, 32632);
  EXPECT_GT(placed.crs.offset.x(), 100000.0);  // easting
  EXPECT_NEAR(placed.crs.offset.z(), 500.0, 100.0);
  const MapperRegistry registry = DefaultMapperRegistry();
  bool found = false;
  for (const auto& [name, doc] : registry.Names()) found = found || name == "terrain";
  EXPECT_TRUE(found);
  // Without data: a warning, no files, no crash.
  TerrainMapper empty(TerrainOptions{}, core::NullLogger());
  ctx.out_dir = test::MakeTempDir("terrain_mapper_empty");
  EXPECT_TRUE(empty.WriteLayers(ctx).files.empty());
}

}  // namespace
}  // namespace fieldslam::mappers::terrain
