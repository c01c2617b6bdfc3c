#include "mappers/vegetation/vegetation_mapper.hpp"

#include <cmath>
#include <unordered_set>

#include "core/geodesy.hpp"
#include "mappers/terrain/direct_georeference.hpp"
#include "mappers/vegetation/tree_outputs.hpp"
#include "mappers/vegetation/tree_pipeline.hpp"

namespace fieldslam::mappers::vegetation {

terrain::TerrainOptions VegetationMapper::ForVegetation(terrain::TerrainOptions t,
                                                        const VegetationOptions& v) {
  t.keyframe_voxel_m = v.keyframe_voxel_m;
  t.max_range_m = v.max_range_m;
  return t;
}

VegetationMapper::VegetationMapper(terrain::TerrainOptions terrain,
                                   const VegetationOptions& options, core::LoggerPtr logger)
    : AnchoredMapper(logger),
      ground_(ForVegetation(std::move(terrain), options), logger),
      options_(options) {}

void VegetationMapper::AddKeyframeData(const core::KeyframeData& data) {
  ground_.AddKeyframeData(data);
  const auto points = CleanPoints(data);
  if (!points) return;
  // One return per voxel (the first), within range: the rays keep their own noise.
  KeyframeRays k;
  k.origin = data.T_body_lidar.translation.cast<float>();
  std::unordered_set<std::int64_t> seen;
  const double voxel = options_.keyframe_voxel_m, r = options_.max_range_m;
  for (const Eigen::Vector3f& p : *points) {
    if (r > 0.0 && (p - k.origin).norm() > r) continue;
    const auto axis = [voxel](float v) {
      return (static_cast<std::int64_t>(std::floor(v / voxel)) + (1 << 20)) & ((1 << 21) - 1);
    };
    if (seen.insert((axis(p.x()) << 42) | (axis(p.y()) << 21) | axis(p.z())).second)
      k.points.push_back(p);
  }
  rays_[data.keyframe_id] = std::move(k);
}

RayPoints VegetationMapper::PlaceRays(const LayerContext& ctx,
                                      const terrain::PlacedCloud& cloud) const {
  std::vector<Eigen::Vector3d> points, origins;
  RayPoints out;
  for (const auto& [id, k] : rays_) {
    const core::KeyframePose* pose = PoseOf(id);
    if (pose == nullptr) continue;
    const Eigen::Vector3d o = pose->T_world_body * k.origin.cast<double>();
    for (const Eigen::Vector3f& p : k.points) {
      points.push_back(pose->T_world_body * p.cast<double>());
      origins.push_back(o);
      out.keyframes.push_back(id);
    }
  }
  if (ctx.geo_origin && !points.empty()) {  // as terrain::TerrainMapper::Place
    for (auto& p : points) p = ctx.T_geo_world * p;
    for (auto& p : origins) p = ctx.T_geo_world * p;
    core::UtmPosition zone;
    points = terrain::ToUtmPoints(points, *ctx.geo_origin, &zone);
    origins = terrain::ToUtmPoints(origins, *ctx.geo_origin, &zone);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    out.points.push_back((points[i] - cloud.crs.offset).cast<float>());
    out.origins.push_back((origins[i] - cloud.crs.offset).cast<float>());
  }
  return out;
}

LayerOutput VegetationMapper::WriteLayers(const LayerContext& ctx) {
  const terrain::PlacedCloud cloud = ground_.Place(ctx);
  LayerOutput out;
  out.mapper = name();
  if (cloud.points.empty()) {
    Warn("no_points", "vegetation: no placed points; no vegetation layer written");
    return out;
  }
  const terrain::TerrainResult ground = ground_.Compute(cloud);
  TreeResult trees = DetectTrees(ground, options_.trees, *logger_);
  const std::size_t refitted = RefineDbhAlongRays(trees, PlaceRays(ctx, cloud), options_.trees.dbh);
  counts_.Set("dbh_refitted_along_rays", static_cast<double>(refitted));
  out = WriteTreeOutputs(ctx.out_dir, trees, ground, cloud.crs);
  out.mapper = name();
  out.figures.push_back({"dbh_refitted_along_rays", static_cast<double>(refitted), "",
                         "DBH refitted along the rays"});
  return out;
}

MapperModule Module() {
  return {"vegetation",
          "trees on the terrain layer's ground: stems, DBH, instances, density map "
          "(docs/VEGETATION.md)",
          {core::SectionSpec::Of<VegetationOptions>(
              "vegetation",
              "vegetation layer: trees (stems, DBH by circle fit, stem-seeded instances, "
              "height, crown radius, kernel density; orchard paper) and plants")},
          [](const MapperSetup& s) {
            terrain::TerrainOptions t;
            s.load_section("terrain", core::VisitOf(t));
            VegetationOptions v;
            s.load_section("vegetation", core::VisitOf(v));
            return std::make_unique<VegetationMapper>(t, v, s.logger);
          }};
}

}  // namespace fieldslam::mappers::vegetation
