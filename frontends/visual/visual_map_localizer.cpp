#include "frontends/visual/visual_map_localizer.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/units.hpp"
#include "frontends/api/frontend.hpp"
#include "frontends/visual/keyframe_features.hpp"

namespace fieldslam::frontends::visual {

void VisualLocalizationOptions::Visit(core::ConfigVisitor& v) {
  v.Field("candidates", candidates,
          core::Spec("",
                     "map keyframes verified per keyframe at most, nearest (or best "
                     "bag-of-words score) first")
              .Range(1, 100));
  v.Field("search_radius_m", search_radius_m,
          core::Spec("m", "map keyframes farther from the predicted pose are not candidates")
              .Range(0.1, 10000.0));
  v.Field("max_view_angle_deg", max_view_angle_deg,
          core::Spec("deg", "nor those whose optical axis is turned more from the prediction's")
              .Range(1.0, 180.0));
  VisitMatchFields(v, max_hamming, ratio, max_reprojection_px, ransac_iterations);
  v.Field("min_inliers", min_inliers,
          core::Spec("", "inliers a fit to a map keyframe needs after the stereo refinement")
              .Range(6, 100000));
  v.Field("lost_after_poor_fits", lost_after_poor_fits,
          core::Spec("", "poor fits in a row before the bag-of-words search over the whole map")
              .Range(1, 1000));
  v.Field("max_correction_m", max_correction_m,
          core::Spec("m", "a fit that moved the prediction farther is poor (a look-alike place)")
              .Min(0.0));
  v.Field("initial_pose", initial_pose,
          core::Spec("",
                     "where the body starts in the map, [x y z (m) roll pitch yaw (deg)]; "
                     "empty: from a GNSS fix (the map's georeference) or the bag-of-words "
                     "search over the map's keyframes"));
  v.Field("initial_search_radius_m", initial_search_radius_m,
          core::Spec("m",
                     "map keyframes this much farther from a given start or GNSS fix are "
                     "candidates too")
              .Min(0.0));
  v.Section("vocabulary", vocabulary,
            "the bag of binary words of the search, trained on the map's descriptors at load");
}

std::optional<core::SE3> InitialPoseOf(const VisualLocalizationOptions& options) {
  return GivenStartPose(options.initial_pose, "visual_frontend.localization.initial_pose");
}

namespace {

TrackingOptions WithRansac(TrackingOptions tracking, const VisualLocalizationOptions& options) {
  tracking.ransac_threshold_px = options.max_reprojection_px;
  tracking.ransac_iterations = options.ransac_iterations;
  return tracking;
}

}  // namespace

VisualMapLocalizer::VisualMapLocalizer(std::vector<core::MapKeyframePose> poses,
                                       std::vector<StereoFeatures> features,
                                       const VisualLocalizationOptions& options,
                                       const RectifiedCamera& camera,
                                       const core::SE3& T_body_rectified,
                                       const TrackingOptions& tracking, double information_scale)
    : poses_(std::move(poses)),
      features_(std::move(features)),
      options_(options),
      camera_(camera),
      T_body_rectified_(T_body_rectified),
      tracking_(WithRansac(tracking, options)),
      information_scale_(information_scale),
      vocabulary_(options.vocabulary) {
  std::vector<std::vector<loop::BinaryDescriptor>> images;
  images.reserve(features_.size());
  for (const StereoFeatures& f : features_) {
    images.push_back(BinaryDescriptorsOf(f));
    num_features_ += f.size();
  }
  // The map's own descriptors train the vocabulary (the same map gives the same words).
  if (num_features_ > 0) {
    vocabulary_.Train(images);
    for (const auto& d : images) words_.push_back(vocabulary_.Transform(d));
  }
}

VisualMapFit VisualMapLocalizer::Verify(const StereoFeatures& features, std::size_t k,
                                        const core::SE3& guess) const {
  VisualMapFit fit;
  fit.map_keyframe = poses_[k].stamp_ns;
  const std::vector<PoseObservation> observations =
      MatchToStored(features, features_[k], camera_, options_.max_hamming, options_.ratio);
  fit.matches = static_cast<int>(observations.size());
  if (fit.matches < options_.min_inliers) return fit;
  const core::SE3& T_world_map_body = poses_[k].T_world_body;
  // PnP in the map keyframe's rectified camera: the new camera there.
  const core::SE3 camera_guess =
      T_body_rectified_.Inverse() * T_world_map_body.Inverse() * guess * T_body_rectified_;
  const PoseEstimate est = EstimatePose(observations, camera_guess, camera_, tracking_);
  fit.inliers = est.inliers;
  fit.inlier_ratio = fit.matches > 0 ? static_cast<double>(est.inliers) / fit.matches : 0.0;
  if (!est.ok || est.inliers < options_.min_inliers) return fit;
  fit.T_world_body =
      T_world_map_body * T_body_rectified_ * est.T_world_camera * T_body_rectified_.Inverse();
  // Rectified-camera tangent -> body tangent (Ad of T_body_rectified) -> [dt in the world,
  // dphi] (diag(R_world_body, I)).
  core::Matrix6d B = core::Matrix6d::Identity();
  B.topLeftCorner<3, 3>() = fit.T_world_body.rotation.toRotationMatrix();
  const core::Matrix6d A_inv = (B * T_body_rectified_.Adjoint()).inverse();
  fit.information = information_scale_ * A_inv.transpose() * est.information * A_inv;
  fit.information = 0.5 * (fit.information + fit.information.transpose()).eval();
  if (!fit.information.allFinite() || !fit.T_world_body.translation.allFinite()) return fit;
  const Eigen::SelfAdjointEigenSolver<core::Matrix6d> eig(fit.information);
  const double weakest = eig.eigenvalues().minCoeff();
  if (weakest > 0.0) fit.weakest_sigma = 1.0 / std::sqrt(weakest);
  fit.good = true;
  return fit;
}

VisualMapFit VisualMapLocalizer::Best(const StereoFeatures& features,
                                      const std::vector<std::size_t>& ks,
                                      const core::SE3& guess) const {
  VisualMapFit best;
  int verified = 0;
  for (const std::size_t k : ks) {
    if (verified >= options_.candidates) break;
    ++verified;
    VisualMapFit fit = Verify(features, k, guess);
    const bool better = fit.good != best.good ? fit.good : fit.inliers > best.inliers;
    if (better || verified == 1) best = std::move(fit);
  }
  best.verified = verified;
  return best;
}

std::vector<std::size_t> VisualMapLocalizer::Near(const core::SE3& guess, double radius,
                                                  bool check_view) const {
  const Eigen::Vector3d axis =
      guess.rotation * (T_body_rectified_.rotation * Eigen::Vector3d::UnitZ());
  const double min_cos = std::cos(core::DegToRad(options_.max_view_angle_deg));
  std::vector<std::pair<double, std::size_t>> near;
  for (std::size_t k = 0; k < poses_.size(); ++k) {
    const core::SE3& T = poses_[k].T_world_body;
    const double d = (T.translation - guess.translation).norm();
    if (!(d <= radius)) continue;
    const Eigen::Vector3d a = T.rotation * (T_body_rectified_.rotation * Eigen::Vector3d::UnitZ());
    if (check_view && a.dot(axis) < min_cos) continue;
    near.emplace_back(d, k);
  }
  std::sort(near.begin(), near.end());
  std::vector<std::size_t> out;
  for (const auto& n : near) out.push_back(n.second);
  return out;
}

VisualMapFit VisualMapLocalizer::Track(const StereoFeatures& features,
                                       const core::SE3& guess) const {
  VisualMapFit fit = Best(features, Near(guess, options_.search_radius_m, true), guess);
  if (fit.good &&
      (fit.T_world_body.translation - guess.translation).norm() > options_.max_correction_m)
    fit.good = false;
  return fit;
}

VisualMapFit VisualMapLocalizer::Search(const StereoFeatures& features,
                                        const std::vector<core::SE3>& guesses) const {
  VisualMapFit best;
  for (const core::SE3& g : guesses) {
    VisualMapFit fit = Best(
        features, Near(g, options_.search_radius_m + options_.initial_search_radius_m, false), g);
    if (fit.good != best.good ? fit.good : fit.inliers > best.inliers) best = std::move(fit);
  }
  if (!guesses.empty() || words_.empty()) return best;
  // Every map keyframe by its bag-of-words score, best first.
  const loop::BowVector q = vocabulary_.Transform(BinaryDescriptorsOf(features));
  std::vector<std::pair<double, std::size_t>> ranked;
  for (std::size_t k = 0; k < words_.size(); ++k)
    ranked.emplace_back(-loop::L1Score(q, words_[k]), k);
  std::sort(ranked.begin(), ranked.end());
  std::vector<std::size_t> ks;
  for (const auto& r : ranked) ks.push_back(r.second);
  // PnP's guess: each candidate's own pose (RANSAC does not need a close one).
  for (std::size_t i = 0; i < ks.size() && i < static_cast<std::size_t>(options_.candidates); ++i) {
    VisualMapFit fit = Verify(features, ks[i], poses_[ks[i]].T_world_body);
    fit.verified = static_cast<int>(i + 1);
    if (i == 0 || (fit.good != best.good ? fit.good : fit.inliers > best.inliers))
      best = std::move(fit);
  }
  return best;
}

core::SE3 VisualMapLocalizer::NearestKeyframe(const Eigen::Vector3d& p_world) const {
  std::size_t best = 0;
  for (std::size_t k = 1; k < poses_.size(); ++k)
    if ((poses_[k].T_world_body.translation - p_world).norm() <
        (poses_[best].T_world_body.translation - p_world).norm())
      best = k;
  return poses_.empty() ? core::SE3() : poses_[best].T_world_body;
}

}  // namespace fieldslam::frontends::visual
