#pragma once
/// The visual frontend of the estimator: StereoOdometry per stereo frame, and per keyframe pair
/// the relative pose composed from the frame-to-frame measurements with its information.
///
/// Frames: the estimator's body frame; the left camera is at T_body_camera (calibration). Per
/// frame the prediction is the estimator's motion model (IMU propagation when an IMU runs)
/// mapped into the camera, else StereoOdometry's constant velocity. The odometry
/// T_odom_body = T_body_camera T_world_camera T_body_camera^-1 is reported as the frame pose,
/// and every tracked frame is proposed as a keyframe (the estimator's policy decides).
///
/// Information between keyframes a and b: the covariances S_k = (information_scale * I_k)^-1
/// of the frame motions k in (a, b] (right perturbation, visual_types.hpp) are composed as
///   S_ab = sum_k Ad(T_kb^-1) S_k Ad(T_kb^-1)^T,
/// moved into the body frame with Ad(T_body_camera), and into the factor's tangent
/// [dt in a, dphi] with diag(R_ab, I). A pair bridged by a lost or re-initialized frame (a
/// prediction, not a measurement) gets no constraint.
///
/// Tight coupling (`coupling: tight`): no relative poses; instead, at each keyframe, the stereo
/// observations (u_left, v, u_right) of the landmarks the odometry tracked in that frame go to
/// the graph (EstimatorContext::Add) as landmarks anchored in the first keyframe that saw them
/// in stereo (initial bearing and inverse depth from that keyframe's stereo match, disparity at
/// least min_anchor_disparity_px; the backend estimates both). The frame-to-frame odometry then
/// only predicts and interpolates the per-frame outputs, so nothing is counted twice. The camera
/// registered (a core::StereoCameraModel handed to EstimatorContext::Add) is the rectified left
/// camera, T_body_camera T_left_rectified.
///
/// Loop closure (`loop_closure.enabled`, either coupling): each keyframe's stereo features go to
/// a VisualLoopCloser (visual_loop_closure.hpp); a verified closure is offered to a
/// loop::LoopGuard, and what the guard hands back goes to the graph as a relative pose marked
/// loop_closure (the estimator's backend.loop_loss applies), as the LiDAR frontend's
/// place-recognition closures do.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/se3.hpp"
#include "frontends/api/frontend.hpp"
#include "frontends/api/frontend_registry.hpp"
#include "frontends/api/map_track.hpp"
#include "frontends/loop/loop_guard.hpp"
#include "frontends/visual/keyframe_features.hpp"
#include "frontends/visual/stereo_odometry.hpp"
#include "frontends/visual/visual_loop_closure.hpp"
#include "frontends/visual/visual_map_localizer.hpp"

namespace fieldslam::frontends::visual {

/// How the odometry becomes a measurement for the graph (`visual_frontend:` section).
struct VisualFrontendOptions {
  /// Multiplies the information of every frame motion (landmark errors are correlated: on
  /// KITTI 06 the raw information is about 2x optimistic in variance).
  double information_scale = 0.5;
  bool use_imu_prediction = true;        ///< Predict with the IMU when one runs.
  std::string coupling = "loose";        ///< loose: relative poses; tight: landmark observations.
  double min_anchor_disparity_px = 1.0;  ///< Stereo disparity a landmark's anchor needs, px.
  int max_new_landmarks_per_keyframe = 150;  ///< New anchors per keyframe (tight), at most.
  VisualLoopClosureOptions loop_closure;     ///< Place recognition and verification.
  bool map_features = true;                  ///< Keep the keyframes' features for a saved map.
  int map_max_features = 2000000;            ///< Beyond, later keyframes' features are not kept.
  VisualLocalizationOptions localization;    ///< Registration against a saved map.

  void Visit(core::ConfigVisitor& v) {
    v.Field("information_scale", information_scale,
            core::Spec("",
                       "multiplies the information of the visual relative poses "
                       "(correlated landmark errors make it optimistic)")
                .Range(1e-6, 1.0));
    v.Field("use_imu_prediction", use_imu_prediction,
            core::Spec("",
                       "start each frame's tracking from the IMU propagation when an IMU "
                       "runs"));
    v.Field("coupling", coupling,
            core::Spec("",
                       "loose: a relative pose with PnP information per keyframe pair; tight: "
                       "the tracked landmarks' stereo observations as reprojection factors in "
                       "the window")
                .Choices({"loose", "tight"}));
    v.Field("min_anchor_disparity_px", min_anchor_disparity_px,
            core::Spec("px", "tight: stereo disparity a landmark needs in its anchor keyframe")
                .Min(0.0));
    v.Field("max_new_landmarks_per_keyframe", max_new_landmarks_per_keyframe,
            core::Spec("", "tight: landmarks anchored per keyframe, at most (solve time)").Min(0));
    v.Section("loop_closure", loop_closure,
              "loop closure by place recognition: bag of words, PnP verification, "
              "consistency guard");
    v.Field("map_features", map_features,
            core::Spec("",
                       "keep each keyframe's stereo features (ORB descriptors and points) for "
                       "a saved map, so that a later run can localize on it"));
    v.Field("map_max_features", map_max_features,
            core::Spec("",
                       "features kept for the saved map at most (60 bytes each); later "
                       "keyframes' are not kept")
                .Min(0));
    v.Section("localization", localization,
              "registration of keyframes against a saved map (estimator.mode: localize)");
  }
};

/// StereoFrames -> relative poses between keyframes (stereo visual odometry).
class VisualFrontend final : public Frontend {
 public:
  /// Throws core::Error (kInput) for a bad stereo calibration.
  VisualFrontend(const core::StereoCalibration& calibration, const VisualOdometryOptions& odometry,
                 const VisualFrontendOptions& options, const core::SE3& T_body_camera,
                 core::LoggerPtr logger);

  std::string name() const override { return "visual"; }
  void Consume(const core::Measurement& m, EstimatorContext& ctx) override;
  void OnKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                  EstimatorContext& ctx) override;
  core::Counters Diagnostics() const override { return counts_; }
  bool ReadyToStart() const override { return !localizer_ || track_.start().has_value(); }
  std::optional<StartPose> MapStartPose() const override;
  /// "visual_keyframe_features": each keyframe's stereo features (keyframe_features.hpp).
  std::map<std::string, std::string> MapSections() const override;
  /// Builds the map's registration from its "visual_keyframe_features" (kInput when it has none
  /// or it is malformed; kConfig for a malformed visual_frontend.localization.initial_pose).
  bool LoadMap(const core::LocalizationMap& map) override;
  /// The odometry (its map, camera and options).
  const StereoOdometry& odometry() const { return odometry_; }

 private:
  struct Frame {
    core::SE3 T_world_camera;                            // Odometry pose of the camera.
    core::Matrix6d covariance = core::Matrix6d::Zero();  // Of its motion from the previous.
    bool measured = false;                        // The motion from the previous frame was tracked.
    std::vector<StereoObservation> observations;  // Tracked landmarks (tight coupling).
    StereoFeatures features;                      // For loop closure, when enabled.
  };
  struct Anchor {
    core::Timestamp stamp = 0;
    Eigen::Vector2d bearing = Eigen::Vector2d::Zero();
    double inverse_depth = 0.0;
  };
  void SendObservations(core::Timestamp stamp, EstimatorContext& ctx);
  void CloseLoop(core::Timestamp stamp, EstimatorContext& ctx);
  void RelativePose(core::Timestamp previous, core::Timestamp stamp, EstimatorContext& ctx);
  // The saved map (visual_frontend_map.cpp): the keyframe's features kept for it, or (while
  // localizing) the keyframe registered against it.
  void OnKeyframeMap(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                     EstimatorContext& ctx);
  // Before the first keyframe: looks for the frame in the map; carries a found start along.
  void FindStart(core::Timestamp stamp, EstimatorContext& ctx);
  void TryStart(core::Timestamp stamp, const StereoFeatures& features, EstimatorContext& ctx);
  std::optional<core::SE3> MapGuess(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                                    EstimatorContext& ctx) const;
  void NoteFit(const VisualMapFit& fit);

  StereoOdometry odometry_;
  VisualFrontendOptions options_;
  core::SE3 T_body_camera_;
  std::map<core::Timestamp, Frame> frames_;
  std::optional<core::Timestamp> last_stamp_;
  std::map<std::int64_t, Anchor> anchors_;  // landmark id -> its anchor keyframe (tight)
  bool camera_sent_ = false;
  std::optional<VisualLoopCloser> loop_;  // when loop_closure.enabled
  loop::LoopGuard loop_guard_;
  core::Counters counts_;
  // The saved map's features (mapping) and the localization's state (estimator.mode: localize).
  std::vector<KeyframeFeatures> map_features_;
  std::size_t map_feature_count_ = 0;
  std::unique_ptr<VisualMapLocalizer> localizer_;
  MapTrack<VisualMapFit> track_{"visual", "frame"};
};

/// The visual frontend as a module: name, config sections, factory (registered in
/// frontends/builtin_frontends.cpp).
FrontendModule Module();

}  // namespace fieldslam::frontends::visual
