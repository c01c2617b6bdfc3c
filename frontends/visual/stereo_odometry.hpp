#pragma once
/// StereoOdometry: stereo visual odometry against a local landmark map (the tracking part of
/// ORB-SLAM2's stereo mode, Mur-Artal & Tardos 2017, without bundle adjustment):
///
///   rectify -> ORB with grid bucketing (left, right) -> stereo matching along rows +
///   triangulation -> predict (caller's T_world_camera, e.g. IMU, else constant velocity) ->
///   project the local map, match within a radius -> PnP-RANSAC -> robust stereo LM refinement
///   with information -> keyframe decision -> fuse + create + cull landmarks.
///
/// Bad input never stops it: an empty frame or mismatched image sizes give status kSkipped with
/// the reason in `note`; a frame that cannot be tracked (black, noise, too few inliers) gives
/// kLost with the pose bridged by constant velocity and the map dropped, and the next frame
/// with enough stereo points re-bootstraps the map at the bridged pose (kReinitialized). Only a
/// bad calibration throws (core::Error, at construction). The YAML section is `visual:`.
/// Not thread-safe; one instance per stereo camera. Never changes OpenCV's thread count.

#include <memory>
#include <optional>

#include "core/calibration.hpp"
#include "core/logger.hpp"
#include "core/measurements.hpp"
#include "core/se3.hpp"
#include "frontends/visual/landmark_map.hpp"
#include "frontends/visual/orb_extractor.hpp"
#include "frontends/visual/stereo_matcher.hpp"
#include "frontends/visual/stereo_rectifier.hpp"
#include "frontends/visual/visual_options.hpp"
#include "frontends/visual/visual_types.hpp"

namespace fieldslam::frontends::visual {

/// The stereo visual odometry pipeline.
class StereoOdometry {
 public:
  /// Validates `calibration` (throws core::Error kInput naming the field) and prepares the
  /// rectification maps.
  StereoOdometry(const core::StereoCalibration& calibration,
                 const VisualOdometryOptions& options = {},
                 core::LoggerPtr logger = core::NullLogger());

  /// Processes one stereo frame. `predicted_T_world_camera`: the pose of the recorded left
  /// camera at this frame predicted by the caller (e.g. IMU propagation of the last result);
  /// constant velocity when absent.
  VisualOdometryResult Track(const core::StereoFrame& frame,
                             const std::optional<core::SE3>& predicted_T_world_camera = {});

  /// The rectified camera the observations are expressed in.
  const RectifiedCamera& camera() const { return rectifier_.camera(); }
  /// Maps rectified-left-camera points into the recorded left camera (identity if rectified).
  const core::SE3& T_left_rectified() const { return rectifier_.T_left_rectified(); }
  /// The local map; positions in the rectified world: p_world = T_left_rectified() * p.
  const LandmarkMap& map() const { return map_; }
  /// The options in use.
  const VisualOdometryOptions& options() const { return options_; }
  /// Forgets all state (map, motion, keyframes); the next frame starts a new world.
  void Reset();
  /// Track also returns each frame's stereo features (VisualOdometryResult::features), for
  /// loop closure; off by default, as they are a copy of about 60 kB per frame.
  void KeepStereoFeatures(bool keep) { keep_features_ = keep; }

 private:
  struct FrameData;
  void Bootstrap(const FrameData& data, const core::SE3& T_wr, VisualOdometryResult* result);
  bool TrackMap(const FrameData& data, const core::SE3& T_wr_predicted,
                VisualOdometryResult* result, core::SE3* T_wr, core::Matrix6d* information);
  void UpdateMap(const FrameData& data, const core::SE3& T_wr, VisualOdometryResult* result);
  void AddLandmarks(const FrameData& data, const core::SE3& T_wr, const std::vector<char>& used,
                    VisualOdometryResult* result);
  StereoObservation Observe(const FrameData& data, int feature, const Landmark& l) const;
  core::SE3 PredictRectified(core::Timestamp stamp_ns,
                             const std::optional<core::SE3>& predicted) const;
  core::SE3 ToOutput(const core::SE3& T_wr) const;
  core::SE3 ToRectified(const core::SE3& T_world_camera) const;
  StereoFeatures FeaturesOf(const FrameData& data) const;

  VisualOdometryOptions options_;
  core::LoggerPtr logger_;
  StereoRectifier rectifier_;
  OrbExtractor extractor_;
  OrbExtractor right_extractor_;
  StereoMatcher matcher_;
  LandmarkMap map_;

  bool keep_features_ = false;
  bool started_ = false;      // A frame has been processed (world defined, stamps known).
  bool initialized_ = false;  // The map holds landmarks tracked against.
  core::Timestamp last_stamp_ns_ = 0;
  core::SE3 T_wr_last_;       // Rectified camera in the rectified world, last frame.
  core::SE3 motion_;          // Last measured T_prev_curr (rectified), for constant velocity.
  double motion_dt_s_ = 0.0;  // Its time span, s (0: none measured yet).
  std::int64_t frame_count_ = 0;
  std::int64_t next_keyframe_id_ = 0;
  std::int64_t keyframe_id_ = -1;
  std::int64_t keyframe_frame_ = 0;
  core::SE3 T_wr_keyframe_;
  int keyframe_reference_ = 0;  // Landmarks observed in the last keyframe.
  // Per-frame scratch of the tracking step, consumed by UpdateMap.
  std::vector<MapMatch> inlier_matches_;
  std::vector<int> visible_;
};

}  // namespace fieldslam::frontends::visual
