#pragma once
/// Visual loop closure by place recognition (stereo): a keyframe that looks like an earlier one
/// is registered against that keyframe's stereo points, and the relative pose goes to the graph
/// through the pairwise-consistency guard (VisualFrontend, `visual_frontend.loop_closure`).
///
/// Per keyframe: its left features with a stereo depth (StereoFeatures) are stored, and their
/// descriptors join the bag-of-words place database (frontends/loop/visual_place_database.hpp,
/// which also sets the minimum age of a candidate). The keyframe's descriptors query it; the
/// best `max_verified_candidates` candidates are verified in rank order until one passes: each
/// new feature is matched to the candidate's stored ones (Hamming below `max_hamming`, best
/// below `ratio` times the second best), and PnP-RANSAC then the stereo refinement
/// (pose_refiner.hpp) on those matches give T_candidate_new, accepted with `min_inliers`
/// inliers within `max_reprojection_px`. The information is the refinement's J^T S^-1 J
/// (pixel noise plus the candidate points' triangulation covariance), scaled like the
/// odometry's by `visual_frontend.information_scale`.
///
/// The search does not use the estimate's position (a place is found however far the estimate
/// drifted); the estimates only give PnP a starting guess, beside the RANSAC pose.
///
/// On by default: until the vocabulary is trained it only stores features, and where places
/// come back it closes loops (the figures: docs/VISUAL.md, "Loop closure by place recognition").
///
/// Frames: points and pixels are the rectified left camera's (StereoOdometry::camera());
/// T_body_rectified maps that camera into the estimator's body frame, and the constraint is
/// between body frames, from the earlier keyframe to the new one.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "core/config.hpp"
#include "core/graph_constraints.hpp"
#include "core/se3.hpp"
#include "core/time.hpp"
#include "frontends/loop/loop_guard.hpp"
#include "frontends/loop/visual_place_database.hpp"
#include "frontends/visual/keyframe_features.hpp"
#include "frontends/visual/stereo_rectifier.hpp"
#include "frontends/visual/visual_options.hpp"
#include "frontends/visual/visual_types.hpp"

namespace fieldslam::frontends::visual {

/// Options of VisualLoopCloser (YAML `visual_frontend.loop_closure:`).
struct VisualLoopClosureOptions {
  bool enabled = true;                ///< Look for loop closures by place recognition.
  loop::VisualPlaceOptions place;     ///< The place database (vocabulary, candidate age).
  int max_verified_candidates = 2;    ///< Candidates verified per keyframe at most.
  int max_hamming = 50;               ///< Largest descriptor distance of a match, bits.
  double ratio = 0.8;                 ///< Best distance < ratio * second best.
  double max_reprojection_px = 2.0;   ///< PnP-RANSAC inlier reprojection error, px.
  int ransac_iterations = 300;        ///< PnP-RANSAC iterations.
  int min_inliers = 40;               ///< Inliers a closure needs after the refinement.
  int max_stored_features = 2000000;  ///< Beyond, the oldest keyframes are forgotten (~60 B each).
  loop::LoopGuardOptions guard;       ///< Pairwise consistency before the graph.

  void Visit(core::ConfigVisitor& v) {
    v.Field("enabled", enabled,
            core::Spec("",
                       "look for earlier keyframes of the same place by their ORB bag of words, "
                       "verify them by PnP on their stereo points and hand the consistent ones "
                       "to the graph"));
    v.Section("place", place,
              "the bag-of-words place database (its min_age_keyframes is the candidates' age)");
    v.Field(
        "max_verified_candidates", max_verified_candidates,
        core::Spec("", "place candidates verified per keyframe at most, best first").Range(1, 100));
    VisitMatchFields(v, max_hamming, ratio, max_reprojection_px, ransac_iterations);
    v.Field("min_inliers", min_inliers,
            core::Spec("", "inliers a closure needs after the stereo refinement").Range(6, 100000));
    v.Field("max_stored_features", max_stored_features,
            core::Spec("",
                       "stereo features kept for verification at most (about 60 bytes each); "
                       "beyond, the oldest keyframes are forgotten")
                .Min(1000));
    v.Section("guard", guard, "closures reach the graph only when pairwise consistent");
  }
};

/// What one keyframe's search did (for counters and the log).
struct VisualLoopAttempt {
  loop::VisualPlaceStatus status = loop::VisualPlaceStatus::kNotTrained;  ///< The query's.
  int candidates = 0;                       ///< Place candidates the query returned.
  int verified = 0;                         ///< Candidates verified.
  bool accepted = false;                    ///< The constraint is valid.
  core::RelativePoseConstraint constraint;  ///< from = the earlier keyframe, to = the new one.
  int matches = 0;                          ///< Descriptor matches of the last verification.
  int inliers = 0;                          ///< Its inliers after the refinement.
  double score = 0.0;                       ///< Bag-of-words score of its candidate, 1.
  std::string reason;                       ///< Why the last verification failed.
};

/// Keyframe features, the place database and the geometric verification.
class VisualLoopCloser {
 public:
  /// Current pose estimate of a keyframe's body (nullopt: unknown).
  using PoseOf = std::function<std::optional<core::SE3>(core::Timestamp)>;

  /// `tracking` supplies the refinement's settings (its RANSAC threshold and iterations are
  /// replaced by the options'). Throws kInvalidArgument for out-of-range place options.
  VisualLoopCloser(const VisualLoopClosureOptions& options, const RectifiedCamera& camera,
                   const core::SE3& T_body_rectified, const TrackingOptions& tracking,
                   double information_scale);

  /// Stores keyframe `stamp` (stamps increase), adds it to the place database and looks for an
  /// earlier keyframe of the same place; `pose_of` gives the estimates for PnP's guess.
  VisualLoopAttempt AddKeyframe(core::Timestamp stamp, StereoFeatures features,
                                const PoseOf& pose_of);

  /// Keyframes whose features are stored.
  std::size_t size() const { return stored_.size(); }
  /// Keyframes forgotten to stay within max_stored_features.
  std::size_t forgotten() const { return forgotten_; }
  /// The place database.
  const loop::VisualPlaceDatabase& places() const { return places_; }

 private:
  struct Stored {
    core::Timestamp stamp = 0;
    StereoFeatures features;
  };
  // Matches `query` to `candidate` and solves PnP; fills the attempt's verification fields.
  bool Verify(const StereoFeatures& query, const Stored& candidate, core::Timestamp stamp,
              const PoseOf& pose_of, VisualLoopAttempt* attempt) const;

  VisualLoopClosureOptions options_;
  RectifiedCamera camera_;
  core::SE3 T_body_rectified_;
  TrackingOptions tracking_;
  double information_scale_ = 1.0;
  loop::VisualPlaceDatabase places_;
  std::map<std::int64_t, Stored> stored_;  // database id -> keyframe
  std::int64_t next_id_ = 0;
  std::size_t stored_features_ = 0;
  std::size_t forgotten_ = 0;
};

}  // namespace fieldslam::frontends::visual
