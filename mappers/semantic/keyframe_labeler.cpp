#include "mappers/semantic/keyframe_labeler.hpp"

#include <cmath>

namespace fieldslam::mappers::semantic {
namespace {

struct ImageSize {
  int width = 0, height = 0;
  std::string path;
  bool empty = true;
};

// An image whose pixel buffer does not match its size counts as empty (a pushed image can be
// malformed; reading past its pixels must not happen).
ImageSize SizeOf(const core::Measurement& m) {
  ImageSize s;
  if (const auto* l = std::get_if<std::shared_ptr<const core::LabelImage>>(&m)) {
    const core::ImageU8& im = (*l)->labels;
    s = {im.width, im.height, (*l)->path,
         im.empty() || im.pixels.size() != static_cast<std::size_t>(im.width) * im.height};
  } else if (const auto* c = std::get_if<std::shared_ptr<const core::ColorImage>>(&m)) {
    const core::ColorImage& im = **c;
    s = {im.width, im.height, im.path,
         im.empty() || im.rgb.size() != static_cast<std::size_t>(im.width) * im.height * 3};
  }
  return s;
}

// The LiDAR pose at sweep fraction s relative to the stamp's: the knots interpolated inside the
// sweep, the first or last segment's motion extrapolated outside it (an image before the sweep
// starts or after it ends).
core::SE3 SweepPose(const std::vector<core::SE3>& knots, double s) {
  const int n = static_cast<int>(knots.size()) - 1;
  if (s < 0.0) return core::Interpolate(knots[0], knots[1], s * n);
  if (s > 1.0) return core::Interpolate(knots[n - 1], knots[n], s * n - (n - 1));
  return core::InterpolateKnots(knots, s);
}

}  // namespace

KeyframeLabeler::KeyframeLabeler(const core::CameraIntrinsics& intrinsics,
                                 const core::SE3& T_body_camera, const ProjectionLimits& limits,
                                 std::unique_ptr<LabelSource> source)
    : intrinsics_(intrinsics),
      T_camera_body_(T_body_camera.Inverse()),
      projector_(intrinsics, limits),
      source_(std::move(source)) {}

LabelOutcome KeyframeLabeler::Label(const core::KeyframeData& data,
                                    const std::vector<Eigen::Vector3f>& points,
                                    const core::Measurement& image,
                                    const Eigen::Matrix3f& R_up_body, LabeledPoints* out) {
  out->points.clear();
  out->labels.clear();
  out->confidences.clear();
  LabelOutcome outcome;
  const ImageSize size = SizeOf(image);
  const std::string frame =
      "frame " + size.path + " (t=" + core::FormatSeconds(core::StampOf(image)) + " s)";
  if (size.empty) {
    outcome.problem = frame + " has no pixels (or fewer than its size says)";
    return outcome;
  }
  if (size.width != intrinsics_.width || size.height != intrinsics_.height) {
    outcome.problem = frame + " is " + std::to_string(size.width) + " x " +
                      std::to_string(size.height) + " pixels; the camera's calibration says " +
                      std::to_string(intrinsics_.width) + " x " +
                      std::to_string(intrinsics_.height);
    return outcome;
  }
  // The body's motion from the keyframe stamp to the image's, from the frontend's sweep knots
  // (the LiDAR pose over the sweep relative to the stamp); none without knots.
  core::SE3 T_camera_body = T_camera_body_;
  const double dt = 1e-9 * static_cast<double>(core::StampOf(image) - data.stamp_ns);
  if (dt != 0.0 && data.sweep_knots.size() >= 2 && data.sweep_duration_s > 0.0) {
    const core::SE3 T_lidarstamp_lidarimage =
        SweepPose(data.sweep_knots, (dt - data.sweep_start_s) / data.sweep_duration_s);
    const core::SE3 T_bodyimage_bodystamp =
        data.T_body_lidar * T_lidarstamp_lidarimage.Inverse() * data.T_body_lidar.Inverse();
    T_camera_body = T_camera_body_ * T_bodyimage_bodystamp;
  }
  const Eigen::Matrix3f R = T_camera_body.rotation.toRotationMatrix().cast<float>();
  const Eigen::Vector3f t = T_camera_body.translation.cast<float>();
  const std::vector<ProjectedPoint>& visible = projector_.Visible(points, R, t);
  LabelFrame f;
  f.image = &image;
  f.points = &points;
  f.visible = &visible;
  f.R_up_body = R_up_body;
  LabelProblems problems;
  source_->Label(f, &labels_, &problems);
  outcome.visible = visible.size();
  outcome.ids_outside = problems.ids_outside_table;
  for (std::size_t k = 0; k < visible.size(); ++k) {
    if (labels_[k].label < 0) continue;
    out->points.push_back(points[visible[k].index]);
    out->labels.push_back(static_cast<std::uint8_t>(labels_[k].label));
    out->confidences.push_back(labels_[k].confidence);
  }
  outcome.labeled = out->points.size();
  return outcome;
}

}  // namespace fieldslam::mappers::semantic
