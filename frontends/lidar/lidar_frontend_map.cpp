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

namespace {

[[noreturn]] void MapError(const core::LocalizationMap& map, const std::string& message) {
  core::ErrorLocation at;
  at.file = map.name;
  throw core::Error(core::ErrorKind::kInput, at, message);
}

// The keyframes' poses must be rigid transforms.
void CheckPoses(const core::LocalizationMap& map) {
  for (const core::MapKeyframePose& k : map.keyframes) {
    const Eigen::Quaterniond& q = k.T_world_body.rotation;
    if (!k.T_world_body.translation.allFinite() || !q.coeffs().allFinite() ||
        std::abs(q.norm() - 1.0) > 1e-6)
      MapError(map, "section 'keyframes': the keyframe at t=" + core::FormatSeconds(k.stamp_ns) +
                        " s has no valid pose");
  }
}

}  // namespace

bool LidarFrontend::LoadMap(const core::LocalizationMap& map) {
  CheckLocalizerOptions(options_.localization);
  (void)InitialPoseOf(options_.localization);  // a malformed start is a config error now
  const auto section = map.sections.find(kScansSection);
  if (section == map.sections.end())
    MapError(map, std::string("no '") + kScansSection +
                      "' section: the map was saved without LiDAR scans (lidar_frontend."
                      "map_scans) and the LiDAR cannot localize on it");
  CheckPoses(map);
  const auto scans = DecodeKeyframeScans(section->second, map.name);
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
  if (map.geo_origin && map.T_geo_world) {
    map_geo_ = core::LocalizationMap{};
    map_geo_->geo_origin = map.geo_origin;
    map_geo_->T_geo_world = map.T_geo_world;
  }
  counts_.Set("map_keyframes", static_cast<double>(localizer_->NumKeyframes()));
  counts_.Set("map_points", static_cast<double>(localizer_->NumPoints()));
  return true;
}

std::optional<StartPose> LidarFrontend::MapStartPose() const {
  if (!start_) return std::nullopt;
  // The map pose handed at the first keyframe holds it; this only starts the window there.
  return StartPose{start_carried_.value_or(start_->fit.T_world_body), 1.0, core::DegToRad(5.0)};
}

void LidarFrontend::ConsumeFix(const core::GnssFix& fix) {
  if (!map_geo_ || fix.status == core::GnssFix::Status::kNoFix) return;
  Eigen::Vector3d p_geo = fix.local_position_m;
  if (!fix.local)
    p_geo = core::LocalEnuFrame(*map_geo_->geo_origin)
                .ToEnu({fix.latitude_deg, fix.longitude_deg, fix.altitude_m});
  const Eigen::Vector3d p_world = map_geo_->T_geo_world->Inverse() * p_geo;
  if (p_world.allFinite()) fix_world_ = p_world;
}

bool LidarFrontend::FindStart(core::Timestamp stamp, std::vector<Eigen::Vector3d> points_body,
                              EstimatorContext& ctx) {
  for (auto& p : points_body) p = T_body_lidar_ * p;
  TryStart(stamp, points_body, ctx);
  // While searching, only the newest scan's frame is kept (nothing earlier will be asked for).
  frames_.erase(frames_.begin(), frames_.lower_bound(stamp));
  if (!start_) return false;
  start_carried_ = start_->fit.T_world_body;
  scan_points_[stamp] = std::move(points_body);
  return true;
}

void LidarFrontend::CarryStart(core::Timestamp stamp) {
  if (!start_ || stamp == start_->stamp_ns) return;
  const auto a = frames_.find(start_->stamp_ns);
  const auto b = frames_.find(stamp);
  if (a != frames_.end() && b != frames_.end())
    start_carried_ =
        start_->fit.T_world_body * a->second.T_odom_body.Inverse() * b->second.T_odom_body;
}

void LidarFrontend::TryStart(core::Timestamp stamp, const std::vector<Eigen::Vector3d>& points_body,
                             EstimatorContext& ctx) {
  const MapLocalizerOptions& o = options_.localization;
  // One search per second of data (a global search takes a while).
  if (last_search_ && stamp - *last_search_ < core::FromSeconds(1.0)) return;
  last_search_ = stamp;
  // A given pose or a fix that does not fit the map gives way to the global search.
  constexpr int kGuessedAttempts = 5;
  std::vector<core::SE3> guesses;
  std::string from = "the global search over the map's keyframes";
  const std::optional<core::SE3> given = InitialPoseOf(o);
  if (given && start_failures_ < kGuessedAttempts) {
    guesses = Around(*given, o.initial_search_radius_m);
    from = "the given pose (lidar_frontend.localization.initial_pose)";
  } else if (fix_world_ && start_failures_ < kGuessedAttempts) {
    // The fix's horizontal position; the height of the map's nearest keyframe (a fix's height
    // is its worst coordinate).
    core::SE3 g = localizer_->NearestKeyframe(*fix_world_);
    g.translation.head<2>() = fix_world_->head<2>();
    guesses = Around(g, o.initial_search_radius_m);
    from = "the GNSS fix";
  }
  const MapFit fit = localizer_->Search(points_body, guesses);
  counts_.Add("map_start_attempts");
  if (!fit.good) {
    ++start_failures_;
    counts_.Add("map_start_failures");
    if (start_failures_ == 1 || start_failures_ == kGuessedAttempts)
      ctx.log().Warn("lidar: scan at t=" + core::FormatSeconds(stamp) +
                     " s not found in the map from " + from + " (" + Describe(fit) + ")" +
                     (start_failures_ == 1 ? "; trying again on the next scans"
                                           : "; from now on by the global search"));
    return;
  }
  start_ = Start{stamp, fit};
  NoteFit(fit);
  ctx.log().Info("lidar: found in the map at t=" + core::FormatSeconds(stamp) + " s from " + from +
                 " (" + std::to_string(fit.hypotheses) + " hypotheses; " + Describe(fit) + ")");
}

void LidarFrontend::NoteFit(const MapFit& fit) {
  counts_.Set("map_inlier_ratio", fit.inlier_ratio);
  // Finite for diagnostics.json: 1e9 stands for a direction the map does not constrain.
  counts_.Set("map_weakest_sigma", std::min(fit.weakest_sigma, 1e9));
  counts_.Set("map_fit_good", fit.good ? 1.0 : 0.0);
  counts_.Set("map_lost", lost_ ? 1.0 : 0.0);
  counts_.Set("map_points", static_cast<double>(localizer_->NumPoints()));
}

std::optional<core::SE3> LidarFrontend::MapGuess(std::optional<core::Timestamp> previous,
                                                 core::Timestamp stamp,
                                                 EstimatorContext& ctx) const {
  const auto a = previous ? frames_.find(*previous) : frames_.end();
  const auto b = frames_.find(stamp);
  if (a != frames_.end() && b != frames_.end()) {
    const core::SE3 motion = a->second.T_odom_body.Inverse() * b->second.T_odom_body;
    if (relocalized_ && relocalized_->stamp_ns == *previous)
      return relocalized_->fit.T_world_body * motion;
    if (const auto s = ctx.PredictState(*previous)) return s->T_world_body * motion;
  }
  if (const auto s = ctx.PredictState(stamp)) return s->T_world_body;
  return std::nullopt;
}

void LidarFrontend::LocalizeKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                                     const std::vector<Eigen::Vector3d>& points_body,
                                     EstimatorContext& ctx) {
  MapFit fit;
  bool searched = false;
  if (!previous && start_ && start_->stamp_ns == stamp) {
    fit = start_->fit;
  } else {
    const std::optional<core::SE3> guess = MapGuess(previous, stamp, ctx);
    if (!guess) return;
    if (lost_ && !relocalized_ &&
        (!last_search_ || stamp - *last_search_ >= core::FromSeconds(1.0))) {
      last_search_ = stamp;
      counts_.Add("map_global_searches");
      fit = localizer_->Search(points_body, {});
      searched = true;
    } else {
      fit = localizer_->Track(points_body, *guess);
      if (!fit.good && !lost_) {
        // Yaw hypotheses around the prediction (a drifted IMU after a gap, a fast turn); only
        // the global search may move the estimate farther than max_correction_m.
        counts_.Add("map_local_searches");
        MapFit near = localizer_->Search(points_body, {*guess});
        if ((near.T_world_body.translation - guess->translation).norm() >
            options_.localization.max_correction_m)
          near.good = false;
        if (near.good || near.inlier_ratio > fit.inlier_ratio) fit = near;
      }
    }
  }
  JudgeFit(stamp, fit, searched, ctx);
}

void LidarFrontend::JudgeFit(core::Timestamp stamp, const MapFit& fit, bool searched,
                             EstimatorContext& ctx) {
  counts_.Add("map_registrations");
  const bool confirming = relocalized_.has_value();
  relocalized_.reset();
  if (fit.good && searched) {
    // A global search's answer in a repetitive scene can be a look-alike: it goes to the graph
    // only once the next keyframe, tracked from it by the odometry, fits too.
    relocalized_ = Start{stamp, fit};
    NoteFit(fit);
    return;
  }
  if (!fit.good) {
    counts_.Add("map_poor_fits");
    if (++poor_fits_ >= options_.localization.lost_after_poor_fits && !lost_) {
      lost_ = true;
      counts_.Add("map_tracks_lost");
      ctx.log().Warn("lidar: lost in the map at t=" + core::FormatSeconds(stamp) + " s after " +
                     std::to_string(poor_fits_) + " poor fits (" + Describe(fit) +
                     "); searching the whole map");
    }
    NoteFit(fit);
    return;
  }
  if (lost_ && confirming) {
    counts_.Add("map_relocalized");
    ctx.log().Info("lidar: relocalized in the map at t=" + core::FormatSeconds(stamp) + " s (" +
                   Describe(fit) + ")");
  }
  lost_ = false;
  poor_fits_ = 0;
  NoteFit(fit);
  core::MapPoseConstraint c;
  c.stamp_ns = stamp;
  c.T_world_body = fit.T_world_body;
  c.information = fit.information;
  c.source = name();
  if (!c.information.isZero(0.0)) ctx.Add(c);
}

}  // namespace fieldslam::frontends::lidar
