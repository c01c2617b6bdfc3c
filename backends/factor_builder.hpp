#pragma once
/// Measurements for the graph (core/graph_constraints.hpp) -> factors of the window, plus the
/// priors the estimator needs (gauge, initial speed and biases, alignment, clock offset).

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "backends/backend_options.hpp"
#include "backends/sliding_window.hpp"
#include "core/counters.hpp"
#include "core/graph_constraints.hpp"
#include "frontends/api/frontend.hpp"

namespace fieldslam::backends {

/// A square root S of a symmetric PSD information matrix (S^T S = information); directions
/// with non-positive eigenvalues get no weight.
Eigen::MatrixXd SqrtInformation(const Eigen::MatrixXd& information);

/// The robust loss of loop closures (WindowOptions::loop_loss), or null for "none". The
/// estimator puts it on relative poses with RelativePoseConstraint::loop_closure, in the
/// window, anchored and in the final batch.
std::shared_ptr<ceres::LossFunction> LoopLossOf(const WindowOptions& options);

/// The robust loss of the other relative poses, the odometry between keyframes
/// (WindowOptions::odometry_loss), or null for "none"; in the window and the final batch.
std::shared_ptr<ceres::LossFunction> OdometryLossOf(const WindowOptions& options);

/// Relative pose between two keyframes.
WindowFactor MakeRelativePoseFactor(const core::RelativePoseConstraint& c, std::int64_t from_id,
                                    std::int64_t to_id);
/// A relative pose whose earlier keyframe left the window (a loop closure to an earlier pass):
/// a prior on the later keyframe at T_world_from * T_from_to, the earlier pose held at its
/// estimate `T_world_from` (the information carried over exactly: only its translation rows
/// rotate into the world).
WindowFactor MakeAnchoredRelativePoseFactor(const core::RelativePoseConstraint& c,
                                            const core::SE3& T_world_from, std::int64_t to_id);
/// Preintegrated IMU between two keyframes.
WindowFactor MakeImuFactor(const core::ImuConstraint& c, std::int64_t i, std::int64_t j);

/// Stereo reprojection of a landmark (block kLandmark, id = landmark) anchored in keyframe
/// `anchor_id`, observed in `target_id` (!= anchor_id); extrinsics block kExtrinsics. A NaN
/// u_right gives the right-image row no weight. Robust loss: WindowOptions::landmark_loss.
WindowFactor MakeStereoReprojectionFactor(const core::StereoLandmarkObservation& o,
                                          const core::StereoCameraModel& camera,
                                          std::int64_t anchor_id, std::int64_t target_id,
                                          const WindowOptions& options);
/// The anchor keyframe's own observation (o.target_ns == o.anchor_ns): the landmark block alone
/// (its bearing and inverse depth). Requires a finite u_right.
WindowFactor MakeStereoAnchorFactor(const core::StereoLandmarkObservation& o,
                                    const core::StereoCameraModel& camera,
                                    const WindowOptions& options);
/// Values of the extrinsics block [t q] of a camera.
std::vector<double> ExtrinsicsValues(const core::StereoCameraModel& camera);

/// The landmarks of tight visual coupling: stereo observations (core/graph_constraints.hpp)
/// wait until their anchor keyframe and one more keyframe observe them, then the landmark (a
/// block of its own id, kLandmark: anchor bearing and inverse depth) and its factors enter the
/// window; later
/// observations join while it is there. Once the block left the window (marginalized with its
/// anchor), the next stereo observation of the same frontend landmark re-anchors it as a new
/// block in that keyframe (its earlier information lives in the marginalization prior).
/// After each solve, outlier observations (landmark_outlier_sigma) and landmarks whose depth
/// left [landmark_min_depth_m, landmark_max_depth_m] or that lost their last observation are
/// removed. Every factor that stayed is kept for the final batch, which starts from the
/// landmark's last values in the graph. There (and in the online global solves) the blocks of
/// one frontend landmark are one again: the re-anchored blocks' observations go to its first
/// kept block, so a track longer than the window constrains its whole span.
class LandmarkBook {
 public:
  /// Maps a keyframe stamp to its id (nullopt: not a keyframe).
  using IdOf = std::function<std::optional<std::int64_t>(core::Timestamp)>;
  /// The camera of the observations (registered by the frontend).
  void SetCamera(const core::StereoCameraModel& camera) { camera_ = camera; }
  /// Whether a camera was registered.
  bool has_camera() const { return camera_.has_value(); }
  /// Attaches new observations to the window (see the class comment); `counts` gets
  /// landmark_observations, landmarks_added and landmark_observations_dropped.
  void Attach(const std::vector<core::StereoLandmarkObservation>& observations, const IdOf& id_of,
              SlidingWindow& window, const WindowOptions& options, core::Counters& counts);
  /// After a window solve: prunes outliers and bad landmarks, remembers the inverse depths.
  void AfterSolve(SlidingWindow& window, const WindowOptions& options, core::Counters& counts);
  /// Adds the extrinsics, every kept landmark and its factors to a batch window holding all
  /// keyframes.
  void AddToBatch(SlidingWindow& batch) const;
  /// The same for a global solve prepared elsewhere: the landmarks to activate and, appended to
  /// `factors`, their factors (the extrinsics block is the graph's).
  void BatchFactors(std::vector<std::int64_t>& landmarks, std::vector<WindowFactor>& factors) const;
  /// Landmarks currently in `window`.
  std::size_t InWindow(const SlidingWindow& window) const { return window.Landmarks().size(); }

 private:
  struct Track {
    std::int64_t anchor_id = -1;
    Eigen::Vector2d bearing = Eigen::Vector2d::Zero();  // in the anchor's camera
    double inverse_depth = 0.0;         // initial value; the graph holds it once it entered
    bool in_window = false;             // its block is (or was, until marginalized) in the window
    bool closed = false;                // no new observations are taken
    bool pruned = false;                // removed as bad: not in the batch
    int observations = 0;               // reprojection factors (keyframes besides the anchor)
    std::vector<WindowFactor> factors;  // pending (before in_window) or archived
    std::int64_t frontend_id = -1;      // the frontend's landmark
    core::StereoLandmarkObservation anchor_observation;  // its own, in the anchor keyframe
    // The landmark block's initial values [bearing, inverse depth].
    Eigen::Vector3d Initial() const { return {bearing.x(), bearing.y(), inverse_depth}; }
  };
  std::optional<core::StereoCameraModel> camera_;
  bool extrinsics_set_ = false;
  std::map<std::int64_t, Track> tracks_;          // by landmark block id
  std::map<std::int64_t, std::int64_t> current_;  // frontend landmark id -> its open block
  std::int64_t next_block_ = 0;
};

/// The keyframes a GNSS position is attached to.
struct PositionBracket {
  std::int64_t a = 0;             ///< Earlier keyframe.
  core::Timestamp a_ns = 0;       ///< Its stamp.
  std::optional<std::int64_t> b;  ///< Later keyframe (none: the fix sits on a).
  core::Timestamp b_ns = 0;       ///< Its stamp.
};
/// GNSS position through the alignment (and clock offset when bracketed by two keyframes; and
/// the geo-frame's scale block when `a.estimate_scale`).
WindowFactor MakePositionFactor(const core::PositionConstraint& c, const PositionBracket& bracket,
                                const frontends::GeoAlignment& a, const WindowOptions& options);

/// Prior on a keyframe pose (the gauge of the first keyframe).
WindowFactor MakePosePrior(std::int64_t id, const core::SE3& T_world_body,
                           const core::Matrix6d& information);
/// Prior on a keyframe's [v, b_g, b_a].
WindowFactor MakeSpeedBiasPrior(std::int64_t id, const core::NavState& state,
                                const Eigen::Matrix<double, 9, 1>& sigmas);
/// Prior on the clock offset.
WindowFactor MakeTimeOffsetPrior(double offset_s, double sigma_s);
/// Prior on the geo-frame's scale block.
WindowFactor MakeGeoScalePrior(double scale, double sigma);
/// Prior on the alignment block from its initial closed-form fit.
WindowFactor MakeAlignmentPrior(const frontends::GeoAlignment& a, double translation_sigma_m,
                                double rotation_sigma_rad);

/// Values of the alignment block: [t q] (full) or [tx ty tz yaw] (yaw-only).
std::vector<double> AlignmentValues(const frontends::GeoAlignment& a);
/// The alignment for block values.
core::SE3 AlignmentFromValues(const std::vector<double>& values);

}  // namespace fieldslam::backends
