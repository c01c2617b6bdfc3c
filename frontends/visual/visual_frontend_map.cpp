// VisualFrontend and the saved map: the keyframes' stereo features it keeps for one (mapping),
// and the registration against a loaded one (estimator.mode: localize; docs/LOCALIZATION.md).
#include <sstream>

#include "core/geodesy.hpp"
#include "core/units.hpp"
#include "frontends/visual/visual_frontend.hpp"

namespace fieldslam::frontends::visual {

namespace {

constexpr const char* kFeaturesSection = "visual_keyframe_features";

std::string Describe(const VisualMapFit& fit) {
  std::ostringstream s;
  s.precision(3);
  s << fit.inliers << " inliers of " << fit.matches << " matches with the map keyframe at t="
    << core::FormatSeconds(fit.map_keyframe) << " s, weakest direction sigma "
    << fit.weakest_sigma;
  return s.str();
}

[[noreturn]] void MapError(const core::LocalizationMap& map, const std::string& message) {
  core::ErrorLocation at;
  at.file = map.name;
  throw core::Error(core::ErrorKind::kInput, at, message);
}

}  // namespace

void VisualFrontend::OnKeyframeMap(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                                   EstimatorContext& ctx) {
  const auto frame = frames_.find(stamp);
  if (frame == frames_.end()) return;  // keyframe not at a stereo frame
  const StereoFeatures& features = frame->second.features;
  if (!localizer_) {
    if (!options_.map_features || features.size() == 0 ||
        map_feature_count_ >= static_cast<std::size_t>(options_.map_max_features))
      return;
    map_feature_count_ += features.size();
    map_features_.emplace_back(stamp, features);
    if (map_feature_count_ >= static_cast<std::size_t>(options_.map_max_features))
      ctx.log().Warn("visual: the saved map's features reached visual_frontend.map_max_features "
                     "at t=" +
                     core::FormatSeconds(stamp) + " s; later keyframes' features are not kept");
    return;
  }
  VisualMapFit fit;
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
      fit = localizer_->Search(features, {});
      searched = true;
    } else {
      fit = localizer_->Track(features, *guess);
    }
  }
  JudgeFit(stamp, fit, searched, ctx);
}

std::map<std::string, std::string> VisualFrontend::MapSections() const {
  if (localizer_ || !options_.map_features) return {};
  return {{kFeaturesSection, EncodeKeyframeFeatures(map_features_)}};
}

bool VisualFrontend::LoadMap(const core::LocalizationMap& map) {
  (void)InitialPoseOf(options_.localization);  // a malformed start is a config error now
  const auto section = map.sections.find(kFeaturesSection);
  if (section == map.sections.end())
    MapError(map, std::string("no '") + kFeaturesSection +
                      "' section: the map was saved without stereo features (visual_frontend."
                      "map_features) and the visual frontend cannot localize on it");
  std::map<core::Timestamp, StereoFeatures> by_stamp;
  for (auto& [stamp, f] : DecodeKeyframeFeatures(section->second, map.name))
    by_stamp[stamp] = std::move(f);
  std::vector<core::MapKeyframePose> poses;
  std::vector<StereoFeatures> features;
  for (const core::MapKeyframePose& k : map.keyframes) {
    const auto it = by_stamp.find(k.stamp_ns);
    if (it == by_stamp.end()) continue;
    const Eigen::Quaterniond& q = k.T_world_body.rotation;
    if (!k.T_world_body.translation.allFinite() || !q.coeffs().allFinite() ||
        std::abs(q.norm() - 1.0) > 1e-6)
      MapError(map, "section 'keyframes': the keyframe at t=" + core::FormatSeconds(k.stamp_ns) +
                        " s has no valid pose");
    poses.push_back(k);
    features.push_back(std::move(it->second));
  }
  if (poses.empty())
    MapError(map, std::string("section '") + kFeaturesSection +
                      "': no keyframe's features belong to a keyframe of the map");
  localizer_ = std::make_unique<VisualMapLocalizer>(
      std::move(poses), std::move(features), options_.localization, odometry_.camera(),
      T_body_camera_ * odometry_.T_left_rectified(), odometry_.options().tracking,
      options_.information_scale);
  odometry_.KeepStereoFeatures(true);
  if (map.geo_origin && map.T_geo_world) {
    map_geo_ = core::LocalizationMap{};
    map_geo_->geo_origin = map.geo_origin;
    map_geo_->T_geo_world = map.T_geo_world;
  }
  counts_.Set("map_keyframes", static_cast<double>(localizer_->NumKeyframes()));
  counts_.Set("map_points", static_cast<double>(localizer_->NumFeatures()));
  return true;
}

std::optional<StartPose> VisualFrontend::MapStartPose() const {
  if (!start_) return std::nullopt;
  // The map pose handed at the first keyframe holds it; this only starts the window there.
  return StartPose{start_carried_.value_or(start_->fit.T_world_body), 1.0, core::DegToRad(5.0)};
}

void VisualFrontend::ConsumeFix(const core::GnssFix& fix) {
  if (!map_geo_ || fix.status == core::GnssFix::Status::kNoFix) return;
  Eigen::Vector3d p_geo = fix.local_position_m;
  if (!fix.local)
    p_geo = core::LocalEnuFrame(*map_geo_->geo_origin)
                .ToEnu({fix.latitude_deg, fix.longitude_deg, fix.altitude_m});
  const Eigen::Vector3d p_world = map_geo_->T_geo_world->Inverse() * p_geo;
  if (p_world.allFinite()) fix_world_ = p_world;
}

void VisualFrontend::FindStart(core::Timestamp stamp, EstimatorContext& ctx) {
  const auto frame = frames_.find(stamp);
  if (start_) {
    // Carried along by the odometry until the estimator's first keyframe takes it.
    const auto a = frames_.find(start_->stamp_ns);
    if (a != frames_.end() && stamp != start_->stamp_ns)
      start_carried_ = start_->fit.T_world_body * T_body_camera_ *
                       (a->second.T_world_camera.Inverse() * frame->second.T_world_camera) *
                       T_body_camera_.Inverse();
    return;
  }
  if (frame->second.features.size() > 0) TryStart(stamp, frame->second.features, ctx);
  // While searching, only the newest frame is kept (nothing earlier will be asked for).
  frames_.erase(frames_.begin(), frames_.lower_bound(stamp));
}

void VisualFrontend::TryStart(core::Timestamp stamp, const StereoFeatures& features,
                              EstimatorContext& ctx) {
  const VisualLocalizationOptions& o = options_.localization;
  // One search per second of data.
  if (last_search_ && stamp - *last_search_ < core::FromSeconds(1.0)) return;
  last_search_ = stamp;
  // A given pose or a fix that does not fit the map gives way to the bag-of-words search.
  constexpr int kGuessedAttempts = 5;
  std::vector<core::SE3> guesses;
  std::string from = "the bag-of-words search over the map's keyframes";
  const std::optional<core::SE3> given = InitialPoseOf(o);
  if (given && start_failures_ < kGuessedAttempts) {
    guesses = {*given};
    from = "the given pose (visual_frontend.localization.initial_pose)";
  } else if (fix_world_ && start_failures_ < kGuessedAttempts) {
    core::SE3 g = localizer_->NearestKeyframe(*fix_world_);
    g.translation.head<2>() = fix_world_->head<2>();
    guesses = {g};
    from = "the GNSS fix";
  }
  const VisualMapFit fit = localizer_->Search(features, guesses);
  counts_.Add("map_start_attempts");
  if (!fit.good) {
    ++start_failures_;
    counts_.Add("map_start_failures");
    if (start_failures_ == 1 || start_failures_ == kGuessedAttempts)
      ctx.log().Warn("visual: frame at t=" + core::FormatSeconds(stamp) +
                     " s not found in the map from " + from + " (" + Describe(fit) + ")" +
                     (start_failures_ == 1 ? "; trying again on the next frames"
                                           : "; from now on by the bag-of-words search"));
    return;
  }
  start_ = Start{stamp, fit};
  start_carried_ = fit.T_world_body;
  NoteFit(fit);
  ctx.log().Info("visual: found in the map at t=" + core::FormatSeconds(stamp) + " s from " +
                 from + " (" + Describe(fit) + ")");
}

void VisualFrontend::NoteFit(const VisualMapFit& fit) {
  counts_.Set("map_inlier_ratio", fit.inlier_ratio);
  // Finite for diagnostics.json: 1e9 stands for a direction the map does not constrain.
  counts_.Set("map_weakest_sigma", std::min(fit.weakest_sigma, 1e9));
  counts_.Set("map_fit_good", fit.good ? 1.0 : 0.0);
  counts_.Set("map_lost", lost_ ? 1.0 : 0.0);
}

std::optional<core::SE3> VisualFrontend::MapGuess(std::optional<core::Timestamp> previous,
                                                  core::Timestamp stamp,
                                                  EstimatorContext& ctx) const {
  const auto a = previous ? frames_.find(*previous) : frames_.end();
  const auto b = frames_.find(stamp);
  if (a != frames_.end() && b != frames_.end()) {
    const core::SE3 motion = T_body_camera_ *
                             (a->second.T_world_camera.Inverse() * b->second.T_world_camera) *
                             T_body_camera_.Inverse();
    if (relocalized_ && relocalized_->stamp_ns == *previous)
      return relocalized_->fit.T_world_body * motion;
    if (const auto s = ctx.PredictState(*previous)) return s->T_world_body * motion;
  }
  if (const auto s = ctx.PredictState(stamp)) return s->T_world_body;
  return std::nullopt;
}

void VisualFrontend::JudgeFit(core::Timestamp stamp, const VisualMapFit& fit, bool searched,
                              EstimatorContext& ctx) {
  counts_.Add("map_registrations");
  const bool confirming = relocalized_.has_value();
  relocalized_.reset();
  if (fit.good && searched) {
    // A search's answer in a repetitive scene can be a look-alike: it goes to the graph only
    // once the next keyframe, tracked from it by the odometry, fits too.
    relocalized_ = Start{stamp, fit};
    NoteFit(fit);
    return;
  }
  if (!fit.good) {
    counts_.Add("map_poor_fits");
    if (++poor_fits_ >= options_.localization.lost_after_poor_fits && !lost_) {
      lost_ = true;
      counts_.Add("map_tracks_lost");
      ctx.log().Warn("visual: lost in the map at t=" + core::FormatSeconds(stamp) + " s after " +
                     std::to_string(poor_fits_) + " poor fits (" + Describe(fit) +
                     "); searching the whole map");
    }
    NoteFit(fit);
    return;
  }
  if (lost_ && confirming) {
    counts_.Add("map_relocalized");
    ctx.log().Info("visual: relocalized in the map at t=" + core::FormatSeconds(stamp) + " s (" +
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
  ctx.Add(c);
}

}  // namespace fieldslam::frontends::visual
