#include "mappers/point_map/point_map_mapper.hpp"

#include <cmath>
#include <filesystem>
#include <unordered_map>

#include "io/point_map_io.hpp"

namespace fieldslam::mappers::point_map {
namespace {

struct Accumulator {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
};

std::int64_t VoxelKey(const Eigen::Vector3d& p, double voxel_m) {
  // 21 bits per axis: +-1e6 voxels around the frame's origin.
  const auto axis = [voxel_m](double v) {
    return (static_cast<std::int64_t>(std::floor(v / voxel_m)) + (1 << 20)) & ((1 << 21) - 1);
  };
  return (axis(p.x()) << 42) | (axis(p.y()) << 21) | axis(p.z());
}

}  // namespace

std::vector<Eigen::Vector3d> VoxelCentroids(const std::vector<Eigen::Vector3d>& points,
                                            double voxel_m) {
  std::unordered_map<std::int64_t, Accumulator> grid;
  grid.reserve(points.size());
  std::vector<std::int64_t> order;  // first-seen order: the output does not depend on hashing
  for (const auto& p : points) {
    Accumulator& a = grid[VoxelKey(p, voxel_m)];
    if (a.count == 0) order.push_back(VoxelKey(p, voxel_m));
    a.sum += p;
    ++a.count;
  }
  std::vector<Eigen::Vector3d> out;
  out.reserve(order.size());
  for (const std::int64_t k : order) {
    const Accumulator& a = grid.at(k);
    out.push_back(a.sum / a.count);
  }
  return out;
}

PointMapMapper::PointMapMapper(const PointMapOptions& options, core::LoggerPtr logger)
    : AnchoredMapper(std::move(logger)), options_(options) {}

void PointMapMapper::AddKeyframeData(const core::KeyframeData& data) {
  const auto points = CleanPoints(data);
  if (!points) return;
  std::vector<Eigen::Vector3d> body;
  body.reserve(points->size());
  for (const auto& p : *points) body.push_back(p.cast<double>());
  std::vector<Eigen::Vector3f>& cloud = clouds_[data.keyframe_id];
  cloud.clear();
  for (const auto& p : VoxelCentroids(body, options_.voxel_m)) cloud.push_back(p.cast<float>());
  counts_.Set("keyframes", static_cast<double>(clouds_.size()));
}

std::vector<Eigen::Vector3d> PointMapMapper::WorldPoints(std::size_t* placed) const {
  // Merged in the frame of the first placed keyframe (anchor), then mapped to the world.
  std::vector<Eigen::Vector3d> anchor_points;
  std::optional<core::SE3> T_world_anchor;
  std::size_t n = 0;
  for (const auto& [id, cloud] : clouds_) {
    const core::KeyframePose* pose = PoseOf(id);
    if (pose == nullptr) continue;
    if (!T_world_anchor) T_world_anchor = pose->T_world_body;
    const core::SE3 T_anchor_body = T_world_anchor->Inverse() * pose->T_world_body;
    for (const auto& p : cloud) anchor_points.push_back(T_anchor_body * p.cast<double>());
    ++n;
  }
  if (placed) *placed = n;
  std::vector<Eigen::Vector3d> out = VoxelCentroids(anchor_points, options_.voxel_m);
  for (auto& p : out) p = *T_world_anchor * p;
  return out;
}

LayerOutput PointMapMapper::WriteLayers(const LayerContext& ctx) {
  LayerOutput out;
  out.mapper = name();
  std::size_t placed = 0;
  const std::vector<Eigen::Vector3d> points = WorldPoints(&placed);
  WarnUnplaced(clouds_.size() - placed);
  std::set<std::int64_t> ids;
  for (const auto& [id, cloud] : clouds_) ids.insert(id);
  CountPosesWithoutData(ids);
  const std::filesystem::path dir(ctx.out_dir);
  if (options_.write_ply) {
    io::WritePointMap((dir / "point_map.ply").string(), points);
    out.files.push_back((dir / "point_map.ply").string());
  }
  if (options_.write_pcd) {
    io::WritePointMap((dir / "point_map.pcd").string(), points);
    out.files.push_back((dir / "point_map.pcd").string());
  }
  out.figures.push_back({"points", static_cast<double>(points.size()), "", "map points"});
  out.figures.push_back({"keyframes", static_cast<double>(placed), "", "keyframes placed"});
  out.figures.push_back({"voxel_m", options_.voxel_m, "m", "voxel"});
  counts_.Set("map_points", static_cast<double>(points.size()));
  return out;
}

}  // namespace fieldslam::mappers::point_map
