// VisualFrontend and the saved map: the keyframes' stereo features it keeps for one (mapping),
// and the registration against a loaded one (estimator.mode: localize; docs/LOCALIZATION.md).
#include <sstream>

#include "core/units.hpp"
#include "frontends/visual/visual_frontend.hpp"

namespace fieldslam::frontends::visual {

namespace {

constexpr const char* kFeaturesSection = "visual_keyframe_features";

std::string Describe(const VisualMapFit& fit) {
  std::ostringstream s;
  s.precision(3);
  s << fit.inliers << " inliers of " << fit.matches
    << " matches with the map keyframe at t=" << core::FormatSeconds(fit.map_keyframe)
    << " s, weakest direction sigma " << fit.weakest_sigma;
  return s.str();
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
      ctx.log().Warn(
          "visual: the saved map's features reached visual_frontend.map_max_features "
          "at t=" +
          core::FormatSeconds(stamp) + " s; later keyframes' features are not kept");
    return;
  }
  bool searched = false;
  const std::optional<VisualMapFit> fit = track_.FitKeyframe(
      previous, stamp, MapGuess(previous, stamp, ctx), counts_,
      [&](const core::SE3& guess) { return localizer_->Track(features, guess); },
      [&] { return localizer_->Search(features, {}); }, &searched);
  if (!fit) return;
  track_.Judge(stamp, *fit, searched, options_.localization.lost_after_poor_fits, Describe(*fit),
               name(), ctx, counts_);
}

std::map<std::string, std::string> VisualFrontend::MapSections() const {
  if (localizer_ || !options_.map_features) return {};
  return {{kFeaturesSection, EncodeKeyframeFeatures(map_features_)}};
}

bool VisualFrontend::LoadMap(const core::LocalizationMap& map) {
  (void)InitialPoseOf(options_.localization);  // a malformed start is a config error now
  const std::string& section = MapSectionOf(
      map, kFeaturesSection,
      "the map was saved without stereo features (visual_frontend.map_features) and the visual "
      "frontend cannot localize on it");
  CheckMapPoses(map);
  std::map<core::Timestamp, StereoFeatures> by_stamp;
  for (auto& [stamp, f] : DecodeKeyframeFeatures(section, map.name)) by_stamp[stamp] = std::move(f);
  std::vector<core::MapKeyframePose> poses;
  std::vector<StereoFeatures> features;
  for (const core::MapKeyframePose& k : map.keyframes) {
    const auto it = by_stamp.find(k.stamp_ns);
    if (it == by_stamp.end()) continue;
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
  track_.SetGeoreference(map);
  counts_.Set("map_keyframes", static_cast<double>(localizer_->NumKeyframes()));
  counts_.Set("map_points", static_cast<double>(localizer_->NumFeatures()));
  return true;
}

std::optional<StartPose> VisualFrontend::MapStartPose() const { return track_.StartPoseOf(); }

void VisualFrontend::FindStart(core::Timestamp stamp, EstimatorContext& ctx) {
  const auto frame = frames_.find(stamp);
  if (const auto& start = track_.start()) {
    // Carried along by the odometry until the estimator's first keyframe takes it.
    const auto a = frames_.find(start->stamp_ns);
    if (a != frames_.end() && stamp != start->stamp_ns)
      track_.CarryStart(start->fit.T_world_body * T_body_camera_ *
                        (a->second.T_world_camera.Inverse() * frame->second.T_world_camera) *
                        T_body_camera_.Inverse());
    return;
  }
  if (frame->second.features.size() > 0) TryStart(stamp, frame->second.features, ctx);
  // While searching, only the newest frame is kept (nothing earlier will be asked for).
  frames_.erase(frames_.begin(), frames_.lower_bound(stamp));
}

void VisualFrontend::TryStart(core::Timestamp stamp, const StereoFeatures& features,
                              EstimatorContext& ctx) {
  if (!track_.SearchDue(stamp)) return;
  const auto where = track_.StartGuessOf(
      InitialPoseOf(options_.localization), "visual_frontend.localization.initial_pose",
      [this](const Eigen::Vector3d& p) { return localizer_->NearestKeyframe(p); },
      "the bag-of-words search over the map's keyframes");
  std::vector<core::SE3> guesses;
  if (where.guess) guesses.push_back(*where.guess);
  const VisualMapFit fit = localizer_->Search(features, guesses);
  if (track_.NoteStart(stamp, fit, where.from, Describe(fit), ctx, counts_)) NoteFit(fit);
}

void VisualFrontend::NoteFit(const VisualMapFit& fit) { track_.NoteFit(fit, counts_); }

std::optional<core::SE3> VisualFrontend::MapGuess(std::optional<core::Timestamp> previous,
                                                  core::Timestamp stamp,
                                                  EstimatorContext& ctx) const {
  return track_.GuessFrom(
      frames_, previous, stamp,
      [this](const Frame& a, const Frame& b) {
        return T_body_camera_ * (a.T_world_camera.Inverse() * b.T_world_camera) *
               T_body_camera_.Inverse();
      },
      ctx);
}

}  // namespace fieldslam::frontends::visual
