#pragma once
/// Value types of the visual frontend's results: per-frame status, diagnostics, and the stereo
/// landmark observations a backend turns into stereo reprojection factors
/// (factors/stereo_reprojection_factor.hpp).
///
/// Pixels and bearings are those of the rectified left camera (StereoOdometry::camera()); its
/// pose is T_world_camera * T_left_rectified (identity for rectified rigs such as KITTI).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/se3.hpp"
#include "core/time.hpp"

namespace fieldslam::frontends::visual {

/// What happened to one stereo frame.
enum class TrackingStatus {
  kInitialized,    ///< First usable frame: landmarks bootstrapped, pose = identity.
  kOk,             ///< Tracked against the local map.
  kLost,           ///< Tracking failed; pose = prediction (constant velocity or the caller's).
  kReinitialized,  ///< First usable frame after a loss: new landmarks, pose = prediction.
  kSkipped,        ///< Input unusable (empty or mismatched images); state unchanged.
};

/// Lower-case name of a status ("ok", "lost", ...).
const char* ToString(TrackingStatus status);

/// One landmark seen in one frame, in the rectified left camera.
struct StereoObservation {
  std::int64_t landmark_id = -1;         ///< Landmark id (unique for the odometry's life).
  std::int64_t anchor_keyframe_id = -1;  ///< Keyframe the landmark was created in.
  Eigen::Vector2d pixel_left = Eigen::Vector2d::Zero();  ///< (u, v) in the left image, px.
  /// Column in the right image, px; NaN when this frame has no stereo match of the feature.
  double u_right = std::numeric_limits<double>::quiet_NaN();
  /// u_left - u_right, px; NaN without a stereo match.
  double disparity_px = std::numeric_limits<double>::quiet_NaN();
  int octave = 0;         ///< Pyramid level of the feature.
  double sigma_px = 1.0;  ///< Pixel noise of the observation (1 sigma), px.
  /// Normalized coordinates (x/z, y/z) of the landmark in its anchor keyframe's camera.
  Eigen::Vector2d anchor_bearing = Eigen::Vector2d::Zero();
  double anchor_inverse_depth = 0.0;  ///< 1/z of the landmark in the anchor camera, 1/m.
  bool is_anchor = false;  ///< This frame is the landmark's anchor keyframe (it was created).

  /// True when the observation carries the right image (a stereo residual is possible).
  bool has_right() const { return !std::isnan(u_right); }
};

/// The left features of one frame that have a stereo match, in the rectified left camera (what
/// loop closure stores per keyframe, visual_loop_closure.hpp).
struct StereoFeatures {
  std::vector<std::array<std::uint64_t, 4>> descriptors;  ///< ORB, as OrbExtractor's Descriptor.
  std::vector<Eigen::Vector3f> points;                    ///< Triangulated point, m.
  std::vector<Eigen::Vector2f> pixels;                    ///< (u, v) in the left image, px.
  std::vector<float> u_right;                             ///< Column in the right image, px.
  std::vector<float> sigma_px;  ///< Pixel noise of the feature's level (1 sigma), px.

  std::size_t size() const { return descriptors.size(); }
};

/// Per-frame diagnostics of the frontend.
struct FrameDiagnostics {
  int features_left = 0;        ///< ORB keypoints in the left image.
  int features_right = 0;       ///< ORB keypoints in the right image.
  int stereo_matches = 0;       ///< Left keypoints with a triangulated stereo match.
  int map_landmarks = 0;        ///< Landmarks in the local map before this frame.
  int projected_landmarks = 0;  ///< Landmarks predicted inside the image.
  int tracked_landmarks = 0;    ///< Landmarks matched to a feature (before RANSAC).
  int inliers = 0;              ///< Matches kept by PnP-RANSAC and the refinement.
  double inlier_ratio = 0.0;    ///< inliers / tracked_landmarks.
  /// Median translation-induced image motion of the inliers since their anchor keyframe, px:
  /// the distance between the observed pixel and the anchor bearing rotated into this frame.
  double parallax_px = 0.0;
  bool wide_search = false;   ///< The projection search was retried with wide_radius_px.
  int refine_iterations = 0;  ///< Gauss-Newton iterations of the refinement.
  double final_rms_px = 0.0;  ///< RMS whitened residual of the inliers after refinement.
  double rectify_ms = 0.0;    ///< Rectification time, ms.
  double features_ms = 0.0;   ///< ORB extraction of both images, ms.
  double stereo_ms = 0.0;     ///< Stereo matching and triangulation, ms.
  double tracking_ms = 0.0;   ///< Projection search, PnP-RANSAC, refinement, ms.
  double map_ms = 0.0;        ///< Keyframe decision and map update, ms.
  double total_ms = 0.0;      ///< Whole Track() call, ms.
};

/// The frontend's outcome for one stereo frame.
struct VisualOdometryResult {
  core::Timestamp stamp_ns = 0;                      ///< Frame stamp, ns.
  std::int64_t frame_index = 0;                      ///< Frame number of the source.
  TrackingStatus status = TrackingStatus::kSkipped;  ///< What happened.
  std::string note;  ///< Why a frame was lost or skipped (empty when fine).
  /// Pose of the recorded left camera; world = the left camera at the first usable frame.
  core::SE3 T_world_camera;
  core::SE3 T_world_predicted;  ///< The prediction tracking started from.
  /// Motion since the previous non-skipped frame: T_world_prev^-1 * T_world_camera.
  core::SE3 T_prev_curr;
  /// Information (inverse covariance) of T_prev_curr on the right perturbation
  /// T_prev_curr * Exp(xi), xi = (rho [m], phi [rad]) of core/se3.hpp, with the previous pose
  /// and the local map held fixed: sum over inliers of J^T S^-1 J at the solution, J the
  /// Jacobian of the (u_left, v, u_right) projection, S = the observation's pixel covariance
  /// (sigma_px^2) plus the landmark's position covariance projected into the image (so poorly
  /// triangulated landmarks weigh less). Zero when the frame was not tracked (lost,
  /// initialized, reinitialized, skipped): the pose is then a prediction, not a measurement.
  core::Matrix6d information = core::Matrix6d::Zero();
  bool is_keyframe = false;       ///< This frame became a keyframe.
  std::int64_t keyframe_id = -1;  ///< The keyframe's id when is_keyframe, else the last one's.
  /// Inlier observations of tracked landmarks; in a keyframe also the anchor observations of the
  /// landmarks created in it (is_anchor). These are the per-keyframe observations a backend
  /// uses for stereo reprojection factors.
  std::vector<StereoObservation> observations;
  FrameDiagnostics diagnostics;  ///< Counts and timings.
  /// The frame's stereo features; only when StereoOdometry::KeepStereoFeatures is set and the
  /// frame was tracked or (re)initialized.
  StereoFeatures features;
};

}  // namespace fieldslam::frontends::visual
