#pragma once
/// One keyframe's scan labeled from one camera image: the points (deskewed to the keyframe
/// stamp, body frame) moved to the image's time with the frontend's sweep motion, into the
/// camera with its extrinsics, projected with its intrinsics and distortion, depth-tested, and
/// labeled by the label source. The result stays anchored to the keyframe (body frame at the
/// keyframe stamp), so the mapper places it with the keyframe's newest pose.

#include <memory>
#include <string>
#include <vector>

#include "core/calibration.hpp"
#include "core/keyframe_data.hpp"
#include "mappers/semantic/label_source.hpp"
#include "mappers/semantic/point_projector.hpp"

namespace fieldslam::mappers::semantic {

/// A keyframe's labeled points (body frame at the keyframe stamp).
struct LabeledPoints {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint8_t> labels;
  std::vector<float> confidences;
};

/// Why a keyframe could not be labeled ("" when it was).
struct LabelOutcome {
  std::string problem;          ///< A wrong-size image, say; the mapper warns with it.
  std::size_t visible = 0;      ///< Points in the image and not hidden.
  std::size_t labeled = 0;      ///< Points that got a label.
  std::size_t ids_outside = 0;  ///< Pixels with ids outside the class table.
};

/// The camera and the label source of the semantic mapper.
class KeyframeLabeler {
 public:
  KeyframeLabeler(const core::CameraIntrinsics& intrinsics, const core::SE3& T_body_camera,
                  const ProjectionLimits& limits, std::unique_ptr<LabelSource> source);
  /// Labels `points` (body frame at data.stamp_ns) from `image` into `out` (cleared first).
  /// `R_up_body` rotates the body into a z-up frame (the classical labeler's heights).
  LabelOutcome Label(const core::KeyframeData& data, const std::vector<Eigen::Vector3f>& points,
                     const core::Measurement& image, const Eigen::Matrix3f& R_up_body,
                     LabeledPoints* out);
  const LabelSource& source() const { return *source_; }

 private:
  core::CameraIntrinsics intrinsics_;
  core::SE3 T_camera_body_;
  PointProjector projector_;
  std::unique_ptr<LabelSource> source_;
  std::vector<PointLabel> labels_;  // reused per keyframe
};

}  // namespace fieldslam::mappers::semantic
