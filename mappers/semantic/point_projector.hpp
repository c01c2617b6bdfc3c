#pragma once
/// LiDAR points into a camera image: the pinhole intrinsics with the camera's lens distortion
/// (radial-tangential k1 k2 p1 p2 [k3], or equidistant k1..k4), points behind the camera, out
/// of range, outside the image or beyond the radius where the lens model folds back skipped, and
/// occlusion by a depth test: the projected points' nearest depth per cell of `cell_px` pixels; a
/// point farther than the nearest depth in its cell's 3 x 3 neighbourhood by more than margin +
/// margin_rel * depth is hidden from the camera (the camera sits beside the LiDAR and sees a nearer
/// surface there).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/calibration.hpp"

namespace fieldslam::mappers::semantic {

/// A visible point: its index in the input and its pixel.
struct ProjectedPoint {
  std::uint32_t index = 0;  ///< Index of the point in the projected set.
  float u = 0, v = 0;       ///< Pixel (centre of the top-left pixel = 0, 0).
  float depth = 0;          ///< Depth along the optical axis, m.
};

/// What the depth test and the range gate need.
struct ProjectionLimits {
  double min_range_m = 0.5;
  double max_range_m = 30.0;
  int cell_px = 8;
  double margin_m = 0.1;
  double margin_rel = 0.03;
};

/// The projection of one camera, with buffers reused from frame to frame.
class PointProjector {
 public:
  PointProjector(const core::CameraIntrinsics& intrinsics, const ProjectionLimits& limits);
  /// Pixel of a camera-frame point (z forward); false behind the camera or off the image.
  bool Project(const Eigen::Vector3f& p_cam, float* u, float* v) const;
  /// The visible points of `points` (body frame) seen by the camera at T_camera_body.
  const std::vector<ProjectedPoint>& Visible(const std::vector<Eigen::Vector3f>& points,
                                             const Eigen::Matrix3f& R_camera_body,
                                             const Eigen::Vector3f& t_camera_body);
  int width() const { return intrinsics_.width; }
  int height() const { return intrinsics_.height; }

 private:
  void Distort(float x, float y, float* xd, float* yd) const;

  core::CameraIntrinsics intrinsics_;
  ProjectionLimits limits_;
  float k_[5] = {0, 0, 0, 0, 0};
  float max_radius2_ = 9.0f;  // squared normalized radius the lens model is monotonic up to
  int cells_x_ = 0, cells_y_ = 0;
  std::vector<float> nearest_;              // per cell
  std::vector<ProjectedPoint> candidates_;  // in front, in range, in the image
  std::vector<ProjectedPoint> visible_;
};

}  // namespace fieldslam::mappers::semantic
