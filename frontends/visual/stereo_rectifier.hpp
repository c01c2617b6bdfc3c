#pragma once
/// StereoRectifier: turns a recorded stereo pair into a rectified one (rows are epipolar lines,
/// both cameras share fx, fy, cx, cy; the right camera sits at +baseline along the left's x).
///
/// Already rectified rigs (KITTI, the simulator's pinhole pair) pass through without a copy.
/// Otherwise cv::stereoRectify (radial-tangential, or no distortion) or cv::fisheye::
/// stereoRectify (equidistant) with zero disparity at infinity and alpha = 0 (valid pixels
/// only), then cv::initUndistortRectifyMap / cv::fisheye::initUndistortRectifyMap and a
/// bilinear remap. The rectified left camera is rotated from the recorded one:
/// p_rectified = R * p_left; T_left_rectified() gives the transform between them.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "core/calibration.hpp"
#include "core/measurements.hpp"
#include "core/se3.hpp"

namespace fieldslam::frontends::visual {

/// The rectified stereo camera: shared pinhole intrinsics and the baseline.
struct RectifiedCamera {
  double fx = 0.0;          ///< Focal length along x, pixels.
  double fy = 0.0;          ///< Focal length along y, pixels.
  double cx = 0.0;          ///< Principal point x, pixels.
  double cy = 0.0;          ///< Principal point y, pixels.
  double baseline_m = 0.0;  ///< Right camera centre at (+baseline_m, 0, 0) in the left, m.
  int width = 0;            ///< Image width, pixels.
  int height = 0;           ///< Image height, pixels.
};

/// A rectified pair as OpenCV images (views of the frame's pixels when no remap is needed).
struct RectifiedPair {
  cv::Mat left;   ///< CV_8UC1 rectified left image.
  cv::Mat right;  ///< CV_8UC1 rectified right image.
};

/// Validates a stereo calibration and rectifies pairs with it.
class StereoRectifier {
 public:
  /// Checks the calibration and precomputes the maps. Throws core::Error (kInput, key naming
  /// the field) for a non-positive focal length, differing left/right image sizes, a missing
  /// image size of an unrectified rig, wrong distortion coefficient counts, a non-positive
  /// baseline, or a "rectified" rig whose cameras differ or are rotated.
  explicit StereoRectifier(const core::StereoCalibration& calibration);

  /// The rectified pair of `frame`. Throws core::Error (kInput, naming the frame's stamp and
  /// file) when an image is empty, the two sizes differ or differ from the calibration's.
  RectifiedPair Rectify(const core::StereoFrame& frame) const;
  /// Why `frame` cannot be rectified, or an empty string when it can.
  std::string CheckFrame(const core::StereoFrame& frame) const;

  /// The rectified camera.
  const RectifiedCamera& camera() const { return camera_; }
  /// Maps rectified-left-camera points into the recorded left camera frame (rotation only).
  const core::SE3& T_left_rectified() const { return T_left_rectified_; }
  /// True when pairs are remapped (the rig was not rectified).
  bool remaps() const { return remap_; }

 private:
  RectifiedCamera camera_;
  core::SE3 T_left_rectified_;
  bool remap_ = false;
  int expected_width_ = 0;  // 0: any size (rectified rig without a recorded size).
  int expected_height_ = 0;
  cv::Mat map_left_x_, map_left_y_, map_right_x_, map_right_y_;  // CV_16SC2 + CV_16UC1.
};

/// Checks a stereo calibration the way StereoRectifier does; throws core::Error (kInput).
void ValidateStereoCalibration(const core::StereoCalibration& calibration);

/// A view (no copy) of an ImageU8 as a CV_8UC1 matrix.
cv::Mat AsMat(const core::ImageU8& image);

}  // namespace fieldslam::frontends::visual
