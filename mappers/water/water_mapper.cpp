#include "mappers/water/water_mapper.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <unordered_set>

#include "mappers/water/water_outputs.hpp"

namespace fieldslam::mappers::water {
namespace {

// Heading from the motion over at least this distance (a UAV may yaw while it flies).
constexpr double kHeadingBaseline_m = 1.0;
// Points of the classified cloud that are not water or obstacles: one per voxel of this edge.
constexpr double kOtherVoxel_m = 0.2;

Eigen::Matrix3d Yaw(double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

WaterMapper::WaterMapper(const WaterLayerOptions& options, core::LoggerPtr logger)
    : AnchoredMapper(std::move(logger)), options_(options) {}

void WaterMapper::AddKeyframeData(const core::KeyframeData& data) {
  auto points = CleanPoints(data);
  if (!points) return;
  if (!data.gravity_aligned && !warned_not_aligned_) {
    warned_not_aligned_ = true;
    logger_->Warn(
        "water: the world frame is not gravity-aligned (no IMU runs); the water "
        "layer takes the world's z axis as up");
  }
  Keyframe& kf = keyframes_[data.keyframe_id];
  kf = Keyframe();
  kf.stamp_ns = data.stamp_ns;
  kf.points = std::move(*points);
  counts_.Set("keyframes", static_cast<double>(keyframes_.size()));
  // Analysed at once with the pose handed with the data, so that the layer does not depend on
  // which revision the mapper thread has seen by now; Process takes the others.
  if (data.T_world_body_at_handover) {
    core::KeyframePose pose;
    pose.id = data.keyframe_id;
    pose.stamp_ns = data.stamp_ns;
    pose.T_world_body = *data.T_world_body_at_handover;
    Analyse(kf, pose);
  }
}

void WaterMapper::Process() {
  for (auto& [id, kf] : keyframes_) {
    if (kf.analysed) continue;
    if (const core::KeyframePose* pose = PoseOf(id)) Analyse(kf, *pose);
  }
}

Eigen::Matrix3d WaterMapper::HeadingFrame(const core::KeyframePose& pose) const {
  const Eigen::Vector3d& p = pose.T_world_body.translation;
  for (auto it = recent_positions_.rbegin(); it != recent_positions_.rend(); ++it) {
    const Eigen::Vector2d d = (p - *it).head<2>();
    if (d.norm() >= kHeadingBaseline_m) return Yaw(std::atan2(d.y(), d.x()));
  }
  const Eigen::Vector3d x = pose.T_world_body.rotation * Eigen::Vector3d::UnitX();
  return Yaw(std::atan2(x.y(), x.x()));
}

void WaterMapper::Analyse(Keyframe& kf, const core::KeyframePose& pose) {
  const Eigen::Matrix3d R_world_G = HeadingFrame(pose);
  const Eigen::Matrix3d R_world_body = pose.T_world_body.rotation.toRotationMatrix();
  const Eigen::Matrix3d R_G_body = R_world_G.transpose() * R_world_body;
  const Eigen::Matrix3d R_body_G = R_G_body.transpose();
  std::vector<Eigen::Vector3f> points_G;
  points_G.reserve(kf.points.size());
  const Eigen::Matrix3f R = R_G_body.cast<float>();
  for (const auto& p : kf.points) points_G.push_back(R * p);
  const double body_z = pose.T_world_body.translation.z();
  std::optional<double> expected;
  if (water_z_world_) expected = *water_z_world_ - body_z;
  const ScanAnalysis a = AnalyzeScan(points_G, expected, options_.method);
  kf.analysed = true;
  kf.usable = a.usable;
  kf.dry = a.usable && a.dry;
  counts_.Add("keyframes_analysed");
  if (!a.usable) {
    counts_.Add("keyframes_without_water");
    logger_->Debug("water: keyframe at t=" + core::FormatSeconds(kf.stamp_ns) + " s: " + a.reason);
  } else {
    kf.plane_point = R_body_G * Eigen::Vector3d(0.0, 0.0, a.water_z_G);
    kf.plane_normal = R_body_G * a.plane_normal_G;
    if (a.target_G) kf.target = R_body_G * *a.target_G;
    if (!a.dry) water_z_world_ = body_z + a.water_z_G;
    MeasureAhead(kf, points_G, a, R_body_G);
  }
  recent_positions_.push_back(pose.T_world_body.translation);
  while (recent_positions_.size() > 64) recent_positions_.pop_front();
  Decimate(kf, a);
}

void WaterMapper::MeasureAhead(Keyframe& kf, const std::vector<Eigen::Vector3f>& points_G,
                               const ScanAnalysis& a, const Eigen::Matrix3d& R_body_G) {
  const double x0 = options_.section_ahead_m;
  std::vector<SectionPoint> slab;
  for (std::size_t i = 0; i < points_G.size(); ++i) {
    const Eigen::Vector3d p = points_G[i].cast<double>();
    if (std::abs(p.x() - x0) > options_.method.section_half_length_m) continue;
    if (a.classes[i] == WaterClass::kNoise) continue;
    slab.push_back({p, a.classes[i]});
  }
  const Eigen::Vector3d center(x0, 0.0, a.water_z_G);
  const CrossSection s =
      MeasureSection(slab, center, Eigen::Vector2d::UnitX(), a.water_z_G, a.dry, options_.method);
  if (!s.valid) {
    counts_.Add("sections_not_measured");
    return;
  }
  kf.section = s;
  kf.section_center = R_body_G * center;
  kf.left_edge = R_body_G * Eigen::Vector3d(s.left_edge.x(), s.left_edge.y(), s.water_z);
  kf.right_edge = R_body_G * Eigen::Vector3d(s.right_edge.x(), s.right_edge.y(), s.water_z);
}

void WaterMapper::Decimate(Keyframe& kf, const ScanAnalysis& a) const {
  std::vector<Eigen::Vector3f> kept;
  std::vector<WaterClass> classes;
  std::unordered_set<std::int64_t> voxels;
  const auto key = [](const Eigen::Vector3f& p) {
    const auto c = [](float v) {
      return (static_cast<std::int64_t>(std::floor(v / kOtherVoxel_m)) + (1 << 20)) &
             ((1 << 21) - 1);
    };
    return (c(p.x()) << 42) | (c(p.y()) << 21) | c(p.z());
  };
  for (std::size_t i = 0; i < kf.points.size(); ++i) {
    const WaterClass c = i < a.classes.size() ? a.classes[i] : WaterClass::kOther;
    const bool keep_all = c == WaterClass::kWater || c == WaterClass::kObstacle;
    if (!keep_all && !voxels.insert(key(kf.points[i])).second) continue;
    kept.push_back(kf.points[i]);
    classes.push_back(c);
  }
  kf.points = std::move(kept);
  kf.classes = std::move(classes);
}

WaterLayer WaterMapper::Layer() {
  Process();
  WaterLayer layer;
  std::vector<Eigen::Vector3d> obstacle_points;
  std::size_t unplaced = 0;
  for (const auto& [id, kf] : keyframes_) {
    const core::KeyframePose* pose = PoseOf(id);
    if (pose == nullptr || !kf.analysed) {
      ++unplaced;
      continue;
    }
    const core::SE3& T = pose->T_world_body;
    ++layer.keyframes_analysed;
    if (kf.usable) ++layer.keyframes_usable;
    if (kf.dry) ++layer.keyframes_dry;
    for (std::size_t i = 0; i < kf.points.size(); ++i) {
      const Eigen::Vector3d p = T * kf.points[i].cast<double>();
      layer.points.push_back(p);
      layer.classes.push_back(kf.classes[i]);
      if (kf.classes[i] == WaterClass::kObstacle && !kf.dry) obstacle_points.push_back(p);
    }
    if (kf.target) layer.targets.push_back({kf.stamp_ns, T.translation, T * *kf.target});
  }
  WarnUnplaced(unplaced);
  std::set<std::int64_t> ids;
  for (const auto& [id, kf] : keyframes_) ids.insert(id);
  CountPosesWithoutData(ids);
  layer.path = SmoothPath(layer.targets, options_.method);
  layer.profile = Profile(layer.path);
  layer.obstacles = ClusterObstacles(obstacle_points, options_.method);
  return layer;
}

std::vector<ProfileSample> WaterMapper::Profile(const PathResult& path) const {
  std::vector<ProfileSample> out;
  if (path.path.size() < 2) return out;
  double along = 0.0, next = 0.0;
  for (std::size_t i = 0; i + 1 < path.path.size(); ++i) {
    const Eigen::Vector3d a = path.path[i], b = path.path[i + 1];
    const double len = (b - a).head<2>().norm();
    if (len < 1e-9) continue;
    const Eigen::Vector2d dir = (b - a).head<2>() / len;
    while (next <= along + len) {
      ProfileSample s;
      s.chainage_m = next;
      s.center = a + (b - a) * ((next - along) / len);
      s.direction = dir;
      s.section = Combine(s.center, dir, &s.sections);
      out.push_back(s);
      next += options_.method.profile_step_m;
    }
    along += len;
  }
  return out;
}

CrossSection WaterMapper::Combine(const Eigen::Vector3d& center, const Eigen::Vector2d& direction,
                                  int* count) const {
  struct Near {
    const Keyframe* kf;
    core::SE3 T;
  };
  std::vector<Near> near;
  for (const auto& [id, kf] : keyframes_) {
    const core::KeyframePose* pose = PoseOf(id);
    if (!pose || !kf.section) continue;
    const core::SE3& T = pose->T_world_body;
    if ((T * kf.section_center - center).head<2>().norm() <= options_.section_radius_m)
      near.push_back({&kf, T});
  }
  *count = static_cast<int>(near.size());
  CrossSection out;
  if (near.empty()) {
    out.reason = "no keyframe measured a section within section_radius_m";
    return out;
  }
  std::size_t dry = 0;
  std::vector<double> widths, heights, levels;
  for (const Near& n : near) {
    if (n.kf->section->dry) {
      ++dry;
      continue;
    }
    widths.push_back(n.kf->section->width_m);
    heights.push_back(n.kf->section->height_m);
    levels.push_back((n.T * n.kf->left_edge).z());
  }
  out.valid = true;
  if (2 * dry >= near.size()) {
    out.dry = true;
    return out;
  }
  out.width_m = Median(widths);
  out.height_m = Median(heights);
  out.water_z = Median(levels);
  // Edges of the keyframe whose width is nearest the median.
  const Near* best = nullptr;
  for (const Near& n : near)
    if (!n.kf->section->dry && (!best || std::abs(n.kf->section->width_m - out.width_m) <
                                             std::abs(best->kf->section->width_m - out.width_m)))
      best = &n;
  // Left and right of the path's direction here (a keyframe of the return leg sees them swapped).
  Eigen::Vector2d left = (best->T * best->kf->left_edge).head<2>();
  Eigen::Vector2d right = (best->T * best->kf->right_edge).head<2>();
  const auto side = [&](const Eigen::Vector2d& e) {
    const Eigen::Vector2d d = e - center.head<2>();
    return direction.x() * d.y() - direction.y() * d.x();
  };
  if (side(left) < side(right)) std::swap(left, right);
  out.left_edge = left;
  out.right_edge = right;
  return out;
}

LayerOutput WaterMapper::WriteLayers(const LayerContext& ctx) {
  const WaterLayer layer = Layer();
  LayerOutput out = WriteWaterLayer(layer, ctx);
  out.mapper = name();
  return out;
}

}  // namespace fieldslam::mappers::water
