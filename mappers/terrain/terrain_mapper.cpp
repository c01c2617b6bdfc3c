#include "mappers/terrain/terrain_mapper.hpp"

#include <cmath>
#include <filesystem>
#include <unordered_map>

#include "core/error.hpp"
#include "core/geodesy.hpp"
#include "mappers/terrain/direct_georeference.hpp"
#include "mappers/terrain/terrain_outputs.hpp"
#include "mappers/terrain/traversability.hpp"

namespace fieldslam::mappers::terrain {
namespace {

/// One point (the first) per voxel of edge `voxel_m`.
std::vector<Eigen::Vector3f> VoxelDownsample(const std::vector<Eigen::Vector3f>& points,
                                             double voxel_m) {
  std::unordered_map<std::int64_t, bool> seen;
  seen.reserve(points.size());
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : points) {
    const auto axis = [voxel_m](float v) {
      return (static_cast<std::int64_t>(std::floor(v / voxel_m)) + (1 << 20)) & ((1 << 21) - 1);
    };
    const std::int64_t key = (axis(p.x()) << 42) | (axis(p.y()) << 21) | axis(p.z());
    if (seen.emplace(key, true).second) out.push_back(p);
  }
  return out;
}

/// Centroid per voxel of edge `voxel_m` of the placed points (first-seen order): overlapping
/// scans of one surface average their range noise instead of stacking it, which the cloth,
/// resting on the lowest returns, would otherwise follow down.
std::vector<Eigen::Vector3d> MergeVoxels(const std::vector<Eigen::Vector3d>& points,
                                         double voxel_m) {
  std::unordered_map<std::int64_t, std::size_t> index;
  index.reserve(points.size());
  std::vector<Eigen::Vector3d> sum;
  std::vector<int> count;
  const Eigen::Vector3d origin = points.front();
  for (const auto& p : points) {
    const auto axis = [voxel_m](double v) {
      return (static_cast<std::int64_t>(std::floor(v / voxel_m)) + (1 << 20)) & ((1 << 21) - 1);
    };
    const Eigen::Vector3d q = p - origin;
    const std::int64_t key = (axis(q.x()) << 42) | (axis(q.y()) << 21) | axis(q.z());
    const auto [it, added] = index.emplace(key, sum.size());
    if (added) {
      sum.emplace_back(Eigen::Vector3d::Zero());
      count.push_back(0);
    }
    sum[it->second] += p;
    ++count[it->second];
  }
  for (std::size_t k = 0; k < sum.size(); ++k) sum[k] /= count[k];
  return sum;
}

}  // namespace

TerrainMapper::TerrainMapper(const TerrainOptions& options, core::LoggerPtr logger)
    : AnchoredMapper(std::move(logger)), options_(options) {}

void TerrainMapper::AddKeyframeData(const core::KeyframeData& data) {
  const auto points = CleanPoints(data);
  if (!points) return;
  std::vector<Eigen::Vector3f> near;
  near.reserve(points->size());
  const double r = options_.max_range_m;
  for (const auto& p : *points)
    if (r <= 0.0 || p.norm() <= r) near.push_back(p);
  clouds_[data.keyframe_id] = VoxelDownsample(near, options_.keyframe_voxel_m);
  counts_.Set("keyframes", static_cast<double>(clouds_.size()));
}

PlacedCloud TerrainMapper::Place(const LayerContext& ctx) const {
  PlacedCloud out;
  std::vector<Eigen::Vector3d> world;
  for (const auto& [id, cloud] : clouds_) {
    const core::KeyframePose* pose = PoseOf(id);
    if (pose == nullptr) continue;
    for (const auto& p : cloud) world.push_back(pose->T_world_body * p.cast<double>());
    ++out.keyframes;
  }
  if (world.empty()) return out;
  world = MergeVoxels(world, options_.keyframe_voxel_m);
  if (ctx.geo_origin) {
    for (auto& p : world) p = ctx.T_geo_world * p;
    core::UtmPosition zone;
    world = ToUtmPoints(world, *ctx.geo_origin, &zone);
    out.crs = UtmCrs(zone.zone, zone.northern);
  } else {
    out.crs = LocalCrs("fieldslam run world frame (not georeferenced)");
  }
  out.crs.offset = (world.front() / 100.0).array().round() * 100.0;
  out.points.reserve(world.size());
  for (const auto& p : world) out.points.push_back((p - out.crs.offset).cast<float>());
  return out;
}

TerrainResult TerrainMapper::Compute(const PlacedCloud& cloud) const {
  return ComputeTerrain(cloud.points, options_, *logger_);
}

LayerOutput TerrainMapper::WriteLayers(const LayerContext& ctx) {
  const PlacedCloud cloud = Place(ctx);
  WarnUnplaced(clouds_.size() - cloud.keyframes);
  std::set<std::int64_t> ids;
  for (const auto& [id, c] : clouds_) ids.insert(id);
  CountPosesWithoutData(ids);
  LayerOutput out;
  out.mapper = name();
  if (cloud.points.empty()) {
    Warn("no_points", "terrain: no placed points; no terrain layer written");
    return out;
  }
  const TerrainResult result = Compute(cloud);
  out = WriteTerrainOutputs(result, options_, cloud.crs, ctx.out_dir);
  counts_.Set("points", static_cast<double>(result.points.size()));
  counts_.Set("ground_fraction", result.GroundFraction());
  return out;
}

MapperModule Module() {
  return {"terrain",
          "ground segmentation (CSF), DEM/DSM, slope, roughness, traversability, ground mesh",
          {core::SectionSpec::Of<TerrainOptions>(
              "terrain",
              "terrain mapper: outlier removal, Cloth Simulation Filter (Zhang et al. 2016), "
              "DEM/DSM, slope, roughness, heuristic and fuzzy traversability (fire-mitigation "
              "paper), ground mesh (orchard paper)")},
          [](const MapperSetup& s) {
            TerrainOptions o;
            s.load_section("terrain", core::VisitOf(o));
            FuzzyTraversability check(o.traversability);  // bad memberships fail at start
            (void)check;
            return std::make_unique<TerrainMapper>(o, s.logger);
          }};
}

}  // namespace fieldslam::mappers::terrain
