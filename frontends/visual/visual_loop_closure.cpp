#include "frontends/visual/visual_loop_closure.hpp"

#include <Eigen/LU>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

#include "frontends/visual/keyframe_features.hpp"
#include "frontends/visual/pose_refiner.hpp"

namespace fieldslam::frontends::visual {
namespace {

TrackingOptions VerificationOptions(TrackingOptions tracking,
                                    const VisualLoopClosureOptions& options) {
  tracking.ransac_threshold_px = options.max_reprojection_px;
  tracking.ransac_iterations = options.ransac_iterations;
  return tracking;
}

}  // namespace

VisualLoopCloser::VisualLoopCloser(const VisualLoopClosureOptions& options,
                                   const RectifiedCamera& camera, const core::SE3& T_body_rectified,
                                   const TrackingOptions& tracking, double information_scale)
    : options_(options),
      camera_(camera),
      T_body_rectified_(T_body_rectified),
      tracking_(VerificationOptions(tracking, options)),
      information_scale_(information_scale),
      places_(options.place) {}

VisualLoopAttempt VisualLoopCloser::AddKeyframe(core::Timestamp stamp, StereoFeatures features,
                                                const PoseOf& pose_of) {
  const std::int64_t id = next_id_++;
  const std::vector<loop::BinaryDescriptor> descriptors = BinaryDescriptorsOf(features);
  places_.Add(id, descriptors);
  const loop::VisualPlaceQuery query = places_.Query(descriptors, id);
  VisualLoopAttempt attempt;
  attempt.status = query.status;
  attempt.candidates = static_cast<int>(query.candidates.size());
  for (const loop::VisualPlaceCandidate& c : query.candidates) {
    if (attempt.verified >= options_.max_verified_candidates) break;
    const auto it = stored_.find(c.keyframe_id);
    if (it == stored_.end()) continue;  // forgotten
    ++attempt.verified;
    attempt.score = c.score;
    if (Verify(features, it->second, stamp, pose_of, &attempt)) {
      attempt.accepted = true;
      break;
    }
  }
  // Stored after the search: with place.min_age_keyframes 0 the keyframe is not verified
  // against itself.
  stored_features_ += features.size();
  stored_.emplace(id, Stored{stamp, std::move(features)});
  while (stored_features_ > static_cast<std::size_t>(options_.max_stored_features) &&
         stored_.size() > 1) {
    stored_features_ -= stored_.begin()->second.features.size();
    stored_.erase(stored_.begin());
    ++forgotten_;
  }
  return attempt;
}

bool VisualLoopCloser::Verify(const StereoFeatures& query, const Stored& candidate,
                              core::Timestamp stamp, const PoseOf& pose_of,
                              VisualLoopAttempt* attempt) const {
  const StereoFeatures& old = candidate.features;
  const std::vector<PoseObservation> observations =
      MatchToStored(query, old, camera_, options_.max_hamming, options_.ratio);
  attempt->matches = static_cast<int>(observations.size());
  attempt->inliers = 0;
  std::ostringstream why;
  if (attempt->matches < options_.min_inliers) {
    why << attempt->matches << " descriptor matches, " << options_.min_inliers << " needed";
    attempt->reason = why.str();
    return false;
  }
  // The estimates' relative pose as PnP's guess, in the rectified camera.
  core::SE3 guess;
  const auto a = pose_of(candidate.stamp);
  const auto b = pose_of(stamp);
  if (a && b) guess = T_body_rectified_.Inverse() * a->Inverse() * *b * T_body_rectified_;
  const PoseEstimate est = EstimatePose(observations, guess, camera_, tracking_);
  attempt->inliers = est.inliers;
  if (!est.ok || est.inliers < options_.min_inliers) {
    why << est.inliers << " PnP inliers of " << attempt->matches << " matches (RANSAC "
        << est.ransac_inliers << "), " << options_.min_inliers << " needed";
    attempt->reason = why.str();
    return false;
  }
  core::RelativePoseConstraint& c = attempt->constraint;
  c.from_ns = candidate.stamp;
  c.to_ns = stamp;
  c.T_from_to = T_body_rectified_ * est.T_world_camera * T_body_rectified_.Inverse();
  c.source = "visual_loop";
  c.loop_closure = true;
  // Rectified-camera tangent -> body tangent (Ad of T_body_rectified) -> the factor's
  // [dt in from, dphi] (diag(R_from_to, I)), as the odometry's relative poses.
  core::Matrix6d B = core::Matrix6d::Identity();
  B.topLeftCorner<3, 3>() = c.T_from_to.rotation.toRotationMatrix();
  const core::Matrix6d A_inv = (B * T_body_rectified_.Adjoint()).inverse();
  c.information = information_scale_ * A_inv.transpose() * est.information * A_inv;
  c.information = 0.5 * (c.information + c.information.transpose()).eval();
  if (!c.information.allFinite()) {
    attempt->reason = "the PnP information is not finite";
    return false;
  }
  attempt->reason.clear();
  return true;
}

}  // namespace fieldslam::frontends::visual
