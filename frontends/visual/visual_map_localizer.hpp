#pragma once
/// VisualMapLocalizer: registration of stereo keyframes against a saved map's keyframe features
/// (localization-only mode, estimator.mode: localize; docs/LOCALIZATION.md).
///
/// The map holds each keyframe's stereo features (keyframe_features.hpp) and its pose. A new
/// keyframe's features are matched to a map keyframe's (Hamming with the ratio test), and
/// PnP-RANSAC then the stereo refinement (pose_refiner.hpp) give the new camera in that map
/// keyframe's camera, hence the body's pose in the map's world; its information is the
/// refinement's, scaled by visual_frontend.information_scale, in core::MapPoseConstraint's
/// tangent [dt (world), dphi (body)].
///
/// Which map keyframes: Track tries the `candidates` nearest to a predicted pose (within
/// search_radius_m, optical axes within max_view_angle_deg) and keeps the fit with the most
/// inliers; Search, with no prediction, ranks every map keyframe by its bag-of-words score
/// (a vocabulary trained on the map's own descriptors when the map is loaded) and verifies the
/// best `candidates`.

#include <limits>
#include <vector>

#include "core/config.hpp"
#include "core/map_data.hpp"
#include "core/se3.hpp"
#include "frontends/loop/binary_vocabulary.hpp"
#include "frontends/visual/pose_refiner.hpp"
#include "frontends/visual/stereo_rectifier.hpp"
#include "frontends/visual/visual_types.hpp"

namespace fieldslam::frontends::visual {

/// Options of localization on a saved map (`visual_frontend.localization:`).
struct VisualLocalizationOptions {
  int candidates = 3;                ///< Map keyframes verified per keyframe at most.
  double search_radius_m = 15.0;     ///< Map keyframes farther from the prediction are skipped, m.
  double max_view_angle_deg = 60.0;  ///< And those whose optical axis turns more, deg.
  int max_hamming = 50;              ///< Largest descriptor distance of a match, bits.
  double ratio = 0.8;                ///< Best distance < ratio * second best.
  double max_reprojection_px = 2.0;  ///< PnP-RANSAC inlier reprojection error, px.
  int ransac_iterations = 300;       ///< PnP-RANSAC iterations.
  int min_inliers = 30;              ///< Inliers a fit needs after the refinement.
  int lost_after_poor_fits = 3;      ///< Poor fits in a row before the global search, count.
  /// A track that moved the prediction farther is poor (a look-alike place), m.
  double max_correction_m = 1.5;
  /// The body's pose in the map to start from, [x y z (m) roll pitch yaw (deg)]; empty: a GNSS
  /// fix (with the map's georeference) or the bag-of-words search over the map's keyframes.
  std::vector<double> initial_pose;
  double initial_search_radius_m = 5.0;  ///< Map keyframes this much farther from a start, m.
  loop::VocabularyOptions vocabulary;    ///< The search's vocabulary, trained on the map.

  void Visit(core::ConfigVisitor& v);
};

/// One registration against the map.
struct VisualMapFit {
  core::SE3 T_world_body;            ///< The registered pose.
  core::Timestamp map_keyframe = 0;  ///< The map keyframe it registered against.
  int matches = 0;                   ///< Descriptor matches with that keyframe.
  int inliers = 0;                   ///< Inliers after the refinement.
  double inlier_ratio = 0.0;         ///< inliers / matches, 1.
  /// 1-sigma of the information's weakest direction (m and rad mixed), infinity when a
  /// direction carries nothing.
  double weakest_sigma = std::numeric_limits<double>::infinity();
  /// Information of [dt (world, m), dphi (body, rad)] (core::MapPoseConstraint).
  core::Matrix6d information = core::Matrix6d::Zero();
  int verified = 0;   ///< Map keyframes verified.
  bool good = false;  ///< inliers >= min_inliers.
};

/// The map's keyframe features and their registration.
class VisualMapLocalizer {
 public:
  /// `poses` and `features` are aligned (the map's keyframes that hold features);
  /// T_body_rectified maps the rectified left camera into the body. Throws kConfig for
  /// out-of-range options.
  VisualMapLocalizer(std::vector<core::MapKeyframePose> poses, std::vector<StereoFeatures> features,
                     const VisualLocalizationOptions& options, const RectifiedCamera& camera,
                     const core::SE3& T_body_rectified, const TrackingOptions& tracking,
                     double information_scale);

  /// Registers `features` against the map keyframes near `guess` (T_world_body); a fit farther
  /// than max_correction_m from the guess is poor.
  VisualMapFit Track(const StereoFeatures& features, const core::SE3& guess) const;
  /// Registers `features` against the map keyframes near any of `guesses` (within
  /// initial_search_radius_m more, any view angle), or with `guesses` empty against the best
  /// of the bag-of-words ranking.
  VisualMapFit Search(const StereoFeatures& features, const std::vector<core::SE3>& guesses) const;
  /// The map's keyframe nearest to `p_world` (a GNSS position's orientation guess).
  core::SE3 NearestKeyframe(const Eigen::Vector3d& p_world) const;

  std::size_t NumKeyframes() const { return poses_.size(); }
  std::size_t NumFeatures() const { return num_features_; }

 private:
  // Registers against map keyframe `k` with PnP started from `guess`.
  VisualMapFit Verify(const StereoFeatures& features, std::size_t k, const core::SE3& guess) const;
  // The best fit over map keyframes `ks`, at most `candidates` of them.
  VisualMapFit Best(const StereoFeatures& features, const std::vector<std::size_t>& ks,
                    const core::SE3& guess) const;
  // Map keyframes within `radius` of `guess`, nearest first (view angle checked when asked).
  std::vector<std::size_t> Near(const core::SE3& guess, double radius, bool check_view) const;

  std::vector<core::MapKeyframePose> poses_;
  std::vector<StereoFeatures> features_;
  VisualLocalizationOptions options_;
  RectifiedCamera camera_;
  core::SE3 T_body_rectified_;
  TrackingOptions tracking_;
  double information_scale_ = 1.0;
  loop::BinaryVocabulary vocabulary_;
  std::vector<loop::BowVector> words_;  // per map keyframe
  std::size_t num_features_ = 0;
};

/// The given start (visual_frontend.localization.initial_pose), nullopt when empty; throws
/// kConfig for a malformed one.
std::optional<core::SE3> InitialPoseOf(const VisualLocalizationOptions& options);

}  // namespace fieldslam::frontends::visual
