#include "frontends/visual/stereo_rectifier.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/error.hpp"

namespace fieldslam::frontends::visual {
namespace {

[[noreturn]] void ThrowCalibration(const std::string& key, const std::string& message) {
  core::ErrorLocation where;
  where.key = key;
  throw core::Error(core::ErrorKind::kInput, where, "stereo calibration: " + message);
}

void CheckCamera(const core::CameraIntrinsics& c, const std::string& name) {
  auto positive = [&](double value, const char* field) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      std::ostringstream s;
      s << name << " camera " << field << " = " << value
        << ": a focal length must be positive and finite (pixels)";
      ThrowCalibration(name + "." + field, s.str());
    }
  };
  positive(c.fx, "fx");
  positive(c.fy, "fy");
  if (!std::isfinite(c.cx) || !std::isfinite(c.cy)) {
    ThrowCalibration(name + ".cx", name + " camera principal point is not finite");
  }
  if (c.width < 0 || c.height < 0) {
    ThrowCalibration(name + ".width", name + " camera has a negative image size");
  }
  const std::size_t n = c.distortion_coefficients.size();
  bool ok = true;
  switch (c.distortion_model) {
    case core::DistortionModel::kNone:
      break;
    case core::DistortionModel::kRadialTangential:
      ok = n == 4 || n == 5 || n == 8;
      break;
    case core::DistortionModel::kEquidistant:
      ok = n == 4;
      break;
  }
  if (!ok) {
    std::ostringstream s;
    s << name << " camera: " << n << " distortion coefficients do not fit the "
      << core::ToString(c.distortion_model) << " model (expected "
      << (c.distortion_model == core::DistortionModel::kEquidistant ? "4" : "4, 5 or 8") << ")";
    ThrowCalibration(name + ".distortion_coefficients", s.str());
  }
}

bool Distorted(const core::CameraIntrinsics& c) {
  if (c.distortion_model == core::DistortionModel::kNone) return false;
  for (double k : c.distortion_coefficients) {
    if (k != 0.0) return true;
  }
  return false;
}

cv::Mat ToCv(const Eigen::Matrix3d& m) {
  cv::Mat out(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.at<double>(r, c) = m(r, c);
  }
  return out;
}

cv::Mat Coefficients(const core::CameraIntrinsics& c) {
  if (c.distortion_model == core::DistortionModel::kNone) return cv::Mat::zeros(1, 4, CV_64F);
  cv::Mat d(1, static_cast<int>(c.distortion_coefficients.size()), CV_64F);
  for (std::size_t i = 0; i < c.distortion_coefficients.size(); ++i) {
    d.at<double>(0, static_cast<int>(i)) = c.distortion_coefficients[i];
  }
  return d;
}

}  // namespace

cv::Mat AsMat(const core::ImageU8& image) {
  return cv::Mat(image.height, image.width, CV_8UC1,
                 const_cast<std::uint8_t*>(image.pixels.data()));
}

void ValidateStereoCalibration(const core::StereoCalibration& calibration) {
  CheckCamera(calibration.left, "left");
  CheckCamera(calibration.right, "right");
  const auto& l = calibration.left;
  const auto& r = calibration.right;
  if (l.width != r.width || l.height != r.height) {
    std::ostringstream s;
    s << "left image size " << l.width << "x" << l.height << " differs from right image size "
      << r.width << "x" << r.height;
    ThrowCalibration("right.width", s.str());
  }
  const double baseline = calibration.Baseline();
  if (!(baseline > 0.0) || !std::isfinite(baseline)) {
    ThrowCalibration("T_left_right", "the baseline is zero or not finite");
  }
  if (calibration.rectified) {
    const auto& t = calibration.T_left_right.translation;
    if (Distorted(l) || Distorted(r)) {
      ThrowCalibration("rectified", "a rectified rig must not carry lens distortion");
    }
    if (std::abs(l.fx - r.fx) > 1e-6 * l.fx || std::abs(l.fy - r.fy) > 1e-6 * l.fy ||
        std::abs(l.cx - r.cx) > 1e-3 || std::abs(l.cy - r.cy) > 1e-3) {
      ThrowCalibration("rectified", "a rectified rig needs equal left and right intrinsics");
    }
    if (core::AngleOf(calibration.T_left_right.rotation) > 1e-3 || !(t.x() > 0.0) ||
        std::hypot(t.y(), t.z()) > 1e-2 * t.x()) {
      ThrowCalibration("T_left_right",
                       "a rectified rig needs the right camera at +x of the left, unrotated");
    }
  } else if (l.width <= 0 || l.height <= 0) {
    ThrowCalibration("left.width", "an unrectified rig needs the image size to rectify");
  }
}

StereoRectifier::StereoRectifier(const core::StereoCalibration& calibration) {
  ValidateStereoCalibration(calibration);
  const auto& l = calibration.left;
  const auto& r = calibration.right;
  expected_width_ = l.width;
  expected_height_ = l.height;
  if (calibration.rectified) {
    camera_ = {l.fx, l.fy, l.cx, l.cy, calibration.T_left_right.translation.x(), l.width, l.height};
    return;
  }
  remap_ = true;
  // OpenCV's R, T map points of the first (left) camera into the second: T_right_left.
  const core::SE3 T_right_left = calibration.T_left_right.Inverse();
  const cv::Mat R = ToCv(T_right_left.rotation.toRotationMatrix());
  const cv::Mat T = (cv::Mat_<double>(3, 1) << T_right_left.translation.x(),
                     T_right_left.translation.y(), T_right_left.translation.z());
  const cv::Size size(l.width, l.height);
  const cv::Mat K1 = ToCv(l.K()), K2 = ToCv(r.K());
  const cv::Mat D1 = Coefficients(l), D2 = Coefficients(r);
  cv::Mat R1, R2, P1, P2, Q;
  cv::Mat lx, ly, rx, ry;
  const bool fisheye = l.distortion_model == core::DistortionModel::kEquidistant ||
                       r.distortion_model == core::DistortionModel::kEquidistant;
  if (fisheye) {
    if (l.distortion_model != r.distortion_model) {
      ThrowCalibration("right.distortion_model", "left and right lens models differ");
    }
    cv::fisheye::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q,
                               cv::CALIB_ZERO_DISPARITY, size, 0.0, 1.0);
    cv::fisheye::initUndistortRectifyMap(K1, D1, R1, P1, size, CV_32FC1, lx, ly);
    cv::fisheye::initUndistortRectifyMap(K2, D2, R2, P2, size, CV_32FC1, rx, ry);
  } else {
    cv::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0.0,
                      size);
    cv::initUndistortRectifyMap(K1, D1, R1, P1, size, CV_32FC1, lx, ly);
    cv::initUndistortRectifyMap(K2, D2, R2, P2, size, CV_32FC1, rx, ry);
  }
  cv::convertMaps(lx, ly, map_left_x_, map_left_y_, CV_16SC2);
  cv::convertMaps(rx, ry, map_right_x_, map_right_y_, CV_16SC2);
  camera_.fx = P1.at<double>(0, 0);
  camera_.fy = P1.at<double>(1, 1);
  camera_.cx = P1.at<double>(0, 2);
  camera_.cy = P1.at<double>(1, 2);
  camera_.baseline_m = -P2.at<double>(0, 3) / P2.at<double>(0, 0);
  camera_.width = l.width;
  camera_.height = l.height;
  if (!(camera_.fx > 0.0) || !(camera_.baseline_m > 0.0) || !std::isfinite(camera_.cx)) {
    ThrowCalibration("T_left_right",
                     "rectification failed (the right camera must be to the right of the left)");
  }
  Eigen::Matrix3d R_rect_left;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R_rect_left(i, j) = R1.at<double>(i, j);
  }
  T_left_rectified_ = core::SE3(Eigen::Matrix3d(R_rect_left.transpose()), Eigen::Vector3d::Zero());
}

std::string StereoRectifier::CheckFrame(const core::StereoFrame& frame) const {
  std::ostringstream s;
  auto check = [&](const core::ImageU8& image, const char* side, const std::string& path) {
    if (image.empty()) {
      s << side << " image is empty";
    } else if (image.pixels.size() !=
               static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
      s << side << " image holds " << image.pixels.size() << " pixels, not " << image.width << "x"
        << image.height;
    } else {
      return true;
    }
    if (!path.empty()) s << " (" << path << ")";
    return false;
  };
  if (!check(frame.left, "left", frame.left_path) ||
      !check(frame.right, "right", frame.right_path)) {
    return s.str();
  }
  if (frame.left.width != frame.right.width || frame.left.height != frame.right.height) {
    s << "left image " << frame.left.width << "x" << frame.left.height << " and right image "
      << frame.right.width << "x" << frame.right.height << " differ";
    return s.str();
  }
  if (expected_width_ > 0 &&
      (frame.left.width != expected_width_ || frame.left.height != expected_height_)) {
    s << "images are " << frame.left.width << "x" << frame.left.height
      << " but the calibration is for " << expected_width_ << "x" << expected_height_;
    return s.str();
  }
  return {};
}

RectifiedPair StereoRectifier::Rectify(const core::StereoFrame& frame) const {
  const std::string problem = CheckFrame(frame);
  if (!problem.empty()) {
    core::ErrorLocation where;
    where.file = frame.left_path;
    where.stamp_ns = frame.stamp_ns;
    throw core::Error(core::ErrorKind::kInput, where, "stereo frame: " + problem);
  }
  RectifiedPair pair;
  if (!remap_) {
    pair.left = AsMat(frame.left);
    pair.right = AsMat(frame.right);
    return pair;
  }
  cv::remap(AsMat(frame.left), pair.left, map_left_x_, map_left_y_, cv::INTER_LINEAR);
  cv::remap(AsMat(frame.right), pair.right, map_right_x_, map_right_y_, cv::INTER_LINEAR);
  return pair;
}

}  // namespace fieldslam::frontends::visual
