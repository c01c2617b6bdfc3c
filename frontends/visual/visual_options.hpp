#pragma once
/// Options of the stereo visual frontend (YAML section `visual:`), one struct per component.
///
/// Defaults are chosen for rectified stereo at VGA to KITTI resolution (the sizes of EuRoC,
/// KITTI and the simulator); nothing is tuned to one sequence.

#include "core/config.hpp"

namespace fieldslam::frontends::visual {

/// ORB extraction with grid bucketing.
struct FeatureOptions {
  int num_features = 1000;     ///< Keypoints kept per image after bucketing, count.
  double right_factor = 1.0;   ///< The right image keeps right_factor * num_features, ratio.
  int num_levels = 4;          ///< Pyramid levels, count.
  double scale_factor = 1.2;   ///< Pyramid scale between levels, ratio.
  int fast_threshold = 20;     ///< FAST intensity threshold, grey levels.
  int min_fast_threshold = 7;  ///< FAST threshold retried in cells without corners, grey levels.
  int edge_threshold = 19;     ///< Border without features, pixels (ORB patch 31 needs >= 16).
  int cell_size_px = 40;       ///< Side of a bucketing cell, pixels.

  void Visit(core::ConfigVisitor& v) {
    v.Field("num_features", num_features,
            core::Spec("", "keypoints kept per image after grid bucketing").Range(50, 20000));
    v.Field("right_factor", right_factor,
            core::Spec("",
                       "the right image keeps right_factor * num_features keypoints, so the "
                       "left ones find their partners after bucketing chose differently")
                .Range(1.0, 5.0));
    v.Field("num_levels", num_levels, core::Spec("", "ORB pyramid levels").Range(1, 12));
    v.Field("scale_factor", scale_factor,
            core::Spec("", "scale between pyramid levels").Range(1.05, 2.0));
    v.Field("fast_threshold", fast_threshold,
            core::Spec("grey levels", "FAST corner threshold").Range(1, 100));
    v.Field("min_fast_threshold", min_fast_threshold,
            core::Spec("grey levels",
                       "FAST threshold retried in cells that found no corner "
                       "(weak texture); 0 = no retry")
                .Range(0, 100));
    v.Field("edge_threshold", edge_threshold,
            core::Spec("px", "image border without features").Range(16, 100));
    v.Field("cell_size_px", cell_size_px,
            core::Spec("px", "side of a bucketing cell; features are spread over the cells")
                .Range(8, 1000));
  }
};

/// Left-right matching on rectified images and triangulation.
struct StereoMatchOptions {
  double row_band_px = 2.0;      ///< |v_left - v_right| allowed at pyramid level 0, pixels.
  int max_hamming = 75;          ///< Largest accepted descriptor distance, bits of 256.
  double ratio = 0.85;           ///< Best distance < ratio * second best (Lowe's test).
  int subpixel_half_window = 5;  ///< SAD patch half size for subpixel disparity, pixels.
  int subpixel_search_px = 3;    ///< SAD search +- around the matched column, pixels.
  /// Model fitted through the three SAD costs around the minimum: "parabola" (ORB-SLAM2's; it
  /// suits squared costs and pulls SAD minima towards whole pixels) or "equiangular" (two lines
  /// of equal and opposite slope, the shape of an absolute-difference cost; Shimizu & Okutomi
  /// 2001).
  std::string subpixel_fit = "parabola";
  double min_depth_m = 0.3;       ///< Nearer stereo points are dropped, m.
  double max_depth_m = 60.0;      ///< Farther stereo points are dropped, m.
  double min_disparity_px = 1.0;  ///< Smaller disparities are dropped, pixels.

  void Visit(core::ConfigVisitor& v) {
    v.Field("row_band_px", row_band_px,
            core::Spec("px", "row band of the epipolar search at level 0 (scaled per level)")
                .Range(0.0, 20.0));
    v.Field("max_hamming", max_hamming,
            core::Spec("bits", "largest accepted ORB descriptor distance").Range(1, 256));
    v.Field("ratio", ratio,
            core::Spec("", "best distance must be below ratio * second best").Range(0.1, 1.0));
    v.Field("subpixel_half_window", subpixel_half_window,
            core::Spec("px", "half size of the SAD patch of the subpixel refinement; 0 = off")
                .Range(0, 15));
    v.Field("subpixel_search_px", subpixel_search_px,
            core::Spec("px", "SAD search range around the matched column").Range(1, 10));
    v.Field("subpixel_fit", subpixel_fit,
            core::Spec("",
                       "curve through the three SAD costs around the minimum: parabola "
                       "(ORB-SLAM2) or equiangular (lines of opposite slope, the shape of an "
                       "absolute-difference cost)")
                .Choices({"parabola", "equiangular"}));
    v.Field("min_depth_m", min_depth_m,
            core::Spec("m", "stereo points nearer than this are dropped").Min(0.0));
    v.Field("max_depth_m", max_depth_m,
            core::Spec("m", "stereo points farther than this are dropped").Min(0.0));
    v.Field("min_disparity_px", min_disparity_px,
            core::Spec("px", "stereo points of smaller disparity are dropped").Min(0.0));
  }
};

/// Frame-to-map tracking: projection search, PnP-RANSAC, refinement, loss.
struct TrackingOptions {
  double search_radius_px = 15.0;    ///< Projection search radius at level 0, pixels.
  double wide_radius_px = 60.0;      ///< Radius of the retry when too few matches, pixels.
  int max_hamming = 60;              ///< Largest accepted descriptor distance, bits.
  double ratio = 0.9;                ///< Best < ratio * second best among candidates.
  double ransac_threshold_px = 2.0;  ///< PnP-RANSAC inlier reprojection error, pixels.
  int ransac_iterations = 100;       ///< PnP-RANSAC iterations, count.
  double ransac_confidence = 0.99;   ///< PnP-RANSAC confidence, probability.
  double pixel_sigma_px = 1.0;       ///< Keypoint noise at pyramid level 0, pixels (1 sigma).
  double huber_px = 2.45;            ///< Huber threshold of the refinement (whitened), pixels.
  int refine_iterations = 10;        ///< Gauss-Newton iterations per refinement round, count.
  double outlier_chi2 = 7.815;       ///< Whitened squared error rejecting a stereo residual.
  int min_inliers = 20;              ///< Fewer inliers: tracking is lost, count.
  double min_inlier_ratio = 0.25;    ///< Smaller inliers/matches: tracking is lost.
  double max_translation_m = 5.0;    ///< Larger jumps from the prediction are rejected, m.
  int min_bootstrap_points = 50;     ///< Stereo points needed to start the map, count.

  void Visit(core::ConfigVisitor& v) {
    v.Field("search_radius_px", search_radius_px,
            core::Spec("px",
                       "radius around a landmark's predicted pixel searched for its "
                       "feature (scaled per level)")
                .Range(1.0, 500.0));
    v.Field("wide_radius_px", wide_radius_px,
            core::Spec("px", "radius of the second search when the first finds too few")
                .Range(1.0, 1000.0));
    v.Field("max_hamming", max_hamming,
            core::Spec("bits", "largest accepted descriptor distance to a landmark").Range(1, 256));
    v.Field("ratio", ratio,
            core::Spec("", "best distance must be below ratio * second best").Range(0.1, 1.0));
    v.Field("ransac_threshold_px", ransac_threshold_px,
            core::Spec("px", "PnP-RANSAC inlier reprojection error").Range(0.1, 50.0));
    v.Field("ransac_iterations", ransac_iterations,
            core::Spec("", "PnP-RANSAC iterations").Range(1, 10000));
    v.Field("ransac_confidence", ransac_confidence,
            core::Spec("", "PnP-RANSAC confidence").Range(0.5, 0.99999));
    v.Field("pixel_sigma_px", pixel_sigma_px,
            core::Spec("px", "keypoint noise at level 0 (1 sigma), scaled by the level's scale")
                .Range(0.01, 10.0));
    v.Field("huber_px", huber_px,
            core::Spec("", "Huber threshold of the refinement on whitened residuals")
                .Range(0.1, 100.0));
    v.Field("refine_iterations", refine_iterations,
            core::Spec("", "Gauss-Newton iterations per refinement round").Range(1, 100));
    v.Field("outlier_chi2", outlier_chi2,
            core::Spec("",
                       "whitened squared error beyond which an observation is an outlier "
                       "(7.815 = chi2 95 % of 3 dof)")
                .Min(0.1));
    v.Field("min_inliers", min_inliers,
            core::Spec("", "fewer inliers mean tracking is lost").Range(4, 10000));
    v.Field(
        "min_inlier_ratio", min_inlier_ratio,
        core::Spec("", "a smaller inlier / match ratio means tracking is lost").Range(0.0, 1.0));
    v.Field("max_translation_m", max_translation_m,
            core::Spec("m", "a pose farther than this from the prediction is rejected as lost")
                .Min(0.0));
    v.Field("min_bootstrap_points", min_bootstrap_points,
            core::Spec("", "stereo points a frame needs to start (or restart) the map")
                .Range(4, 100000));
  }
};

/// Keyframes and the local landmark map.
struct MapOptions {
  double keyframe_tracked_ratio = 0.8;  ///< Keyframe when tracked < ratio * keyframe's, ratio.
  int keyframe_min_tracked = 150;       ///< Keyframe when fewer landmarks are tracked, count.
  double keyframe_translation_m = 1.0;  ///< Keyframe after this motion from the last one, m.
  double keyframe_rotation_deg = 10.0;  ///< Keyframe after this rotation, deg.
  int keyframe_max_frames = 10;         ///< Keyframe at least every this many frames, count.
  int max_unseen_frames = 5;            ///< Landmarks unseen this long are culled, frames.
  double min_found_ratio = 0.25;        ///< Cull when found < ratio * predicted visible.
  int max_landmarks = 3000;             ///< Local map size limit (oldest culled), count.
  /// Where a keyframe's stereo measurement of a landmark gets the covariance it is fused with:
  /// "measurement" (its own disparity) or "prediction" (the landmark's predicted depth in that
  /// keyframe). From its own disparity, a measurement that came out too near gets a smaller
  /// covariance than one that came out too far, and the fused depth creeps short.
  std::string fusion_covariance = "measurement";

  void Visit(core::ConfigVisitor& v) {
    v.Field("keyframe_tracked_ratio", keyframe_tracked_ratio,
            core::Spec("",
                       "a frame tracking fewer than this share of the last keyframe's "
                       "landmarks becomes a keyframe")
                .Range(0.0, 1.0));
    v.Field("keyframe_min_tracked", keyframe_min_tracked,
            core::Spec("", "a frame tracking fewer landmarks becomes a keyframe").Min(0));
    v.Field("keyframe_translation_m", keyframe_translation_m,
            core::Spec("m", "motion from the last keyframe that makes a keyframe").Min(0.0));
    v.Field("keyframe_rotation_deg", keyframe_rotation_deg,
            core::Spec("deg", "rotation from the last keyframe that makes a keyframe").Min(0.0));
    v.Field("keyframe_max_frames", keyframe_max_frames,
            core::Spec("", "a keyframe at least every this many frames").Range(1, 1000));
    v.Field("max_unseen_frames", max_unseen_frames,
            core::Spec("", "landmarks not found for this many frames are culled").Range(1, 1000));
    v.Field("min_found_ratio", min_found_ratio,
            core::Spec("",
                       "landmarks found in fewer than this share of the frames that "
                       "should see them are culled")
                .Range(0.0, 1.0));
    v.Field("max_landmarks", max_landmarks,
            core::Spec("", "local map size; the oldest landmarks go first").Range(10, 100000));
    v.Field("fusion_covariance", fusion_covariance,
            core::Spec("",
                       "covariance a keyframe's stereo measurement of a landmark is fused with: "
                       "from its own disparity (measurement) or from the landmark's predicted "
                       "depth (prediction: unbiased at small disparity, where a covariance from "
                       "the noisy disparity weights near errors above far ones)")
                .Choices({"measurement", "prediction"}));
  }
};

/// Everything StereoOdometry is tuned by (YAML section `visual:`).
struct VisualOdometryOptions {
  FeatureOptions features;    ///< ORB extraction.
  StereoMatchOptions stereo;  ///< Left-right matching.
  TrackingOptions tracking;   ///< Frame-to-map tracking.
  MapOptions map;             ///< Keyframes and landmarks.
  /// OpenCV threads for the caller to apply with ApplyOpenCvThreads(); the library itself
  /// never changes OpenCV's global thread count. 0 = leave OpenCV's setting.
  int opencv_threads = 0;
  double max_gap_s = 1.0;  ///< A longer gap between frames is reported in the note, s.

  void Visit(core::ConfigVisitor& v) {
    v.Section("features", features, "ORB extraction with grid bucketing");
    v.Section("stereo", stereo, "left-right matching along rows and triangulation");
    v.Section("tracking", tracking, "projection search, PnP-RANSAC, pose refinement");
    v.Section("map", map, "keyframes and the local landmark map");
    v.Field("opencv_threads", opencv_threads,
            core::Spec("",
                       "OpenCV threads the application sets (cv::setNumThreads) through "
                       "ApplyOpenCvThreads; 0 = leave OpenCV's default")
                .Range(0, 256));
    v.Field("max_gap_s", max_gap_s,
            core::Spec("s", "a longer gap between frames is reported").Min(0.0));
  }
};

/// Applies options.opencv_threads with cv::setNumThreads (global; for applications and
/// benchmarks, never called by the library). Does nothing when it is 0.
void ApplyOpenCvThreads(const VisualOdometryOptions& options);

}  // namespace fieldslam::frontends::visual
