// LidarFrontend and the saved map: the keyframes' scans it keeps for one (mapping), and the
// registration against a loaded one (estimator.mode: localize; docs/LOCALIZATION.md).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/geodesy.hpp"
#include "core/units.hpp"
#include "frontends/lidar/lidar_frontend.hpp"
#include "frontends/lidar/voxel_downsample.hpp"

namespace fieldslam::frontends::lidar {

namespace {

constexpr const char* kScansSection = "lidar_keyframe_scans";

std::string Describe(const MapFit& fit) {
  std::ostringstream s;
  s.precision(3);
  s << "inlier ratio " << fit.inlier_ratio << ", weakest direction sigma " << fit.weakest_sigma;
  return s.str();
}

// Positions around `centre` in the horizontal plane, `radius` apart (the centre first).
std::vector<core::SE3> Around(const core::SE3& centre, double radius) {
  std::vector<core::SE3> out = {centre};
  if (radius <= 0.0) return out;
  for (int k = 0; k < 8; ++k) {
    const double a = core::DegToRad(45.0 * k);
    core::SE3 g = centre;
    g.translation += radius * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    out.push_back(g);
  }
  return out;
}

}  // namespace

void LidarFrontend::OnKeyframeScan(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                                   EstimatorContext& ctx) {
  const auto points = scan_points_.find(stamp);
  if (points == scan_points_.end()) return;
  if (localizer_) {
    LocalizeKeyframe(previous, stamp, points->second, ctx);
  } else {
    if (options_.map_scans &&
        map_scan_points_ < static_cast<std::size_t>(options_.map_max_points)) {
      std::vector<Eigen::Vector3f> kept;
      for (const Eigen::Vector3d& p : VoxelDownsample(points->second, options_.map_scan_voxel_m))
        kept.push_back(p.cast<float>());
      map_scan_points_ += kept.size();
      map_scans_.emplace_back(stamp, std::move(kept));
      if (map_scan_points_ >= static_cast<std::size_t>(options_.map_max_points))
        ctx.log().Warn("lidar: the saved map's scans reached lidar_frontend.map_max_points at t=" +
                       core::FormatSeconds(stamp) + " s; later keyframes' scans are not kept");
    }
    // The first keyframe is never a loop closure's candidate.
    if (options_.loop_closure.enabled && previous) CloseLoop(stamp, points->second, ctx);
  }
  scan_points_.erase(scan_points_.begin(), std::next(points));
}

std::map<std::string, std::string> LidarFrontend::MapSections() const {
  if (localizer_ || !options_.map_scans) return {};
  return {{kScansSection, EncodeKeyframeScans(map_scans_)}};
}

bool LidarFrontend::LoadMap(const core::LocalizationMap& map) {
  CheckLocalizerOptions(options_.localization);
  (void)InitialPoseOf(options_.localization);  // a malformed start is a config error now
  const std::string& section = MapSectionOf(
      map, kScansSection,
      "the map was saved without LiDAR scans (lidar_frontend.map_scans) and the LiDAR cannot "
      "localize on it");
  CheckMapPoses(map);
  const auto scans = DecodeKeyframeScans(section, map.name);
  // The scans by stamp, placed with the keyframes' saved poses.
  std::map<core::Timestamp, const std::vector<Eigen::Vector3f>*> by_stamp;
  for (const auto& [stamp, points] : scans) by_stamp[stamp] = &points;
  core::LocalizationMap placed;
  std::vector<std::vector<Eigen::Vector3f>> clouds;
  for (const core::MapKeyframePose& k : map.keyframes) {
    const auto it = by_stamp.find(k.stamp_ns);
    if (it == by_stamp.end()) continue;
    placed.keyframes.push_back(k);
    clouds.push_back(*it->second);
  }
  if (placed.keyframes.empty())
    MapError(map, std::string("section '") + kScansSection +
                      "': no scan belongs to a keyframe of the map");
  localizer_ = std::make_unique<MapLocalizer>(placed, clouds, options_.localization);
  odometry_.set_keep_points(true);
  track_.SetGeoreference(map);
  counts_.Set("map_keyframes", static_cast<double>(localizer_->NumKeyframes()));
  counts_.Set("map_points", static_cast<double>(localizer_->NumPoints()));
  return true;
}

std::optional<StartPose> LidarFrontend::MapStartPose() const { return track_.StartPoseOf(); }

bool LidarFrontend::FindStart(core::Timestamp stamp, std::vector<Eigen::Vector3d> points_body,
                              EstimatorContext& ctx) {
  for (auto& p : points_body) p = T_body_lidar_ * p;
  TryStart(stamp, points_body, ctx);
  // While searching, only the newest scan's frame is kept (nothing earlier will be asked for).
  frames_.erase(frames_.begin(), frames_.lower_bound(stamp));
  if (!track_.start()) return false;
  scan_points_[stamp] = std::move(points_body);
  return true;
}

void LidarFrontend::CarryStart(core::Timestamp stamp) {
  const auto& start = track_.start();
  if (!start || stamp == start->stamp_ns) return;
  const auto a = frames_.find(start->stamp_ns);
  const auto b = frames_.find(stamp);
  if (a != frames_.end() && b != frames_.end())
    track_.CarryStart(start->fit.T_world_body * a->second.T_odom_body.Inverse() *
                      b->second.T_odom_body);
}

void LidarFrontend::TryStart(core::Timestamp stamp, const std::vector<Eigen::Vector3d>& points_body,
                             EstimatorContext& ctx) {
  const MapLocalizerOptions& o = options_.localization;
  if (!track_.SearchDue(stamp)) return;
  const auto where = track_.StartGuessOf(
      InitialPoseOf(o), "lidar_frontend.localization.initial_pose",
      [this](const Eigen::Vector3d& p) { return localizer_->NearestKeyframe(p); },
      "the global search over the map's keyframes");
  std::vector<core::SE3> guesses;
  if (where.guess) guesses = Around(*where.guess, o.initial_search_radius_m);
  const MapFit fit = localizer_->Search(points_body, guesses);
  if (track_.NoteStart(stamp, fit, where.from,
                       std::to_string(fit.hypotheses) + " hypotheses; " + Describe(fit), ctx,
                       counts_))
    NoteFit(fit);
}

void LidarFrontend::NoteFit(const MapFit& fit) {
  track_.NoteFit(fit, counts_);
  counts_.Set("map_points", static_cast<double>(localizer_->NumPoints()));
}

std::optional<core::SE3> LidarFrontend::MapGuess(std::optional<core::Timestamp> previous,
                                                 core::Timestamp stamp,
                                                 EstimatorContext& ctx) const {
  return track_.GuessFrom(
      frames_, previous, stamp,
      [](const Frame& a, const Frame& b) { return a.T_odom_body.Inverse() * b.T_odom_body; }, ctx);
}

void LidarFrontend::LocalizeKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                                     const std::vector<Eigen::Vector3d>& points_body,
                                     EstimatorContext& ctx) {
  const auto track = [&](const core::SE3& guess) {
    MapFit fit = localizer_->Track(points_body, guess);
    if (fit.good || track_.lost()) return fit;
    // Yaw hypotheses around the prediction (a drifted IMU after a gap, a fast turn); only the
    // global search may move the estimate farther than max_correction_m.
    counts_.Add("map_local_searches");
    MapFit near = localizer_->Search(points_body, {guess});
    if ((near.T_world_body.translation - guess.translation).norm() >
        options_.localization.max_correction_m)
      near.good = false;
    return near.good || near.inlier_ratio > fit.inlier_ratio ? near : fit;
  };
  bool searched = false;
  const std::optional<MapFit> fit = track_.FitKeyframe(
      previous, stamp, MapGuess(previous, stamp, ctx), counts_, track,
      [&] { return localizer_->Search(points_body, {}); }, &searched);
  if (!fit) return;
  track_.Judge(stamp, *fit, searched, options_.localization.lost_after_poor_fits, Describe(*fit),
               name(), ctx, counts_);
  counts_.Set("map_points", static_cast<double>(localizer_->NumPoints()));
}

}  // namespace fieldslam::frontends::lidar
