// Calibration checks and rectification: bad calibrations are clear errors; EuRoC's
// radial-tangential pair is rectified so that matched features share their row; KITTI's
// already rectified pair passes through unchanged.
#include "frontends/visual/stereo_rectifier.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <string>

#include "core/error.hpp"
#include "frontends/visual/stereo_odometry.hpp"
#include "test/frontends/visual/visual_test_support.hpp"
#include "test/support/data.hpp"

namespace fieldslam::frontends::visual {
namespace {

core::StereoCalibration RectifiedRig() {
  core::StereoCalibration c;
  c.left.fx = c.left.fy = 500.0;
  c.left.cx = 320.0;
  c.left.cy = 240.0;
  c.left.width = 640;
  c.left.height = 480;
  c.right = c.left;
  c.rectified = true;
  c.T_left_right.translation = Eigen::Vector3d(0.1, 0.0, 0.0);
  return c;
}

std::string ErrorOf(const core::StereoCalibration& c, core::ErrorKind* kind = nullptr) {
  try {
    StereoOdometry odometry(c);
  } catch (const core::Error& e) {
    if (kind != nullptr) *kind = e.kind();
    return e.what();
  }
  return {};
}

TEST(StereoRectifier, RejectsNonPositiveFocalLength) {
  auto c = RectifiedRig();
  c.left.fx = 0.0;
  core::ErrorKind kind = core::ErrorKind::kIo;
  const std::string message = ErrorOf(c, &kind);
  std::printf("%s\n", message.c_str());
  EXPECT_EQ(kind, core::ErrorKind::kInput);
  EXPECT_NE(message.find("left camera fx = 0"), std::string::npos) << message;
  EXPECT_NE(message.find("must be positive"), std::string::npos) << message;
  c = RectifiedRig();
  c.right.fy = -3.0;
  EXPECT_NE(ErrorOf(c).find("right camera fy = -3"), std::string::npos);
}

TEST(StereoRectifier, RejectsMismatchedImageSizes) {
  auto c = RectifiedRig();
  c.right.width = 752;
  const std::string message = ErrorOf(c);
  std::printf("%s\n", message.c_str());
  EXPECT_NE(message.find("left image size 640x480 differs from right image size 752x480"),
            std::string::npos)
      << message;
}

TEST(StereoRectifier, RejectsOtherBadRigs) {
  auto c = RectifiedRig();
  c.T_left_right.translation.setZero();
  EXPECT_NE(ErrorOf(c).find("baseline"), std::string::npos);
  c = RectifiedRig();
  c.T_left_right.translation.x() = -0.1;  // Right camera on the left: not our convention.
  EXPECT_NE(ErrorOf(c).find("right camera at +x"), std::string::npos);
  c = RectifiedRig();
  c.rectified = false;
  c.left.distortion_model = c.right.distortion_model = core::DistortionModel::kEquidistant;
  c.left.distortion_coefficients = {0.1, 0.01};
  c.right.distortion_coefficients = {0.1, 0.01, 0.0, 0.0};
  EXPECT_NE(ErrorOf(c).find("2 distortion coefficients"), std::string::npos);
  c = RectifiedRig();
  c.rectified = false;
  c.left.width = c.right.width = 0;
  EXPECT_NE(ErrorOf(c).find("needs the image size"), std::string::npos);
  EXPECT_TRUE(ErrorOf(RectifiedRig()).empty());
}

TEST(StereoRectifier, FrameChecksNameTheProblem) {
  const StereoRectifier rectifier(RectifiedRig());
  core::StereoFrame frame;
  frame.stamp_ns = 7;
  frame.left_path = "left/7.png";
  EXPECT_NE(rectifier.CheckFrame(frame).find("left image is empty (left/7.png)"),
            std::string::npos);
  frame.left = {640, 480, std::vector<std::uint8_t>(640 * 480, 0)};
  frame.right = {320, 240, std::vector<std::uint8_t>(320 * 240, 0)};
  EXPECT_NE(rectifier.CheckFrame(frame).find("left image 640x480 and right image 320x240 differ"),
            std::string::npos);
  frame.right = {640, 480, std::vector<std::uint8_t>(640 * 479, 0)};
  EXPECT_NE(rectifier.CheckFrame(frame).find("holds 306560 pixels"), std::string::npos);
  frame.left = frame.right = {320, 240, std::vector<std::uint8_t>(320 * 240, 0)};
  EXPECT_NE(rectifier.CheckFrame(frame).find("calibration is for 640x480"), std::string::npos);
  try {
    rectifier.Rectify(frame);
    ADD_FAILURE() << "no error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.location().stamp_ns, 7);
  }
}

// Median |row difference| of ORB matches between two images (no row constraint).
double MedianRowDifference(const cv::Mat& left, const cv::Mat& right, int* count) {
  auto orb = cv::ORB::create(1500);
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr;
  orb->detectAndCompute(left, cv::noArray(), kl, dl);
  orb->detectAndCompute(right, cv::noArray(), kr, dr);
  cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(dl, dr, knn, 2);
  std::vector<double> dv;
  for (const auto& m : knn) {
    if (m.size() < 2 || m[0].distance > 0.7f * m[1].distance || m[0].distance > 50) continue;
    const auto& a = kl[static_cast<std::size_t>(m[0].queryIdx)].pt;
    const auto& b = kr[static_cast<std::size_t>(m[0].trainIdx)].pt;
    if (a.x - b.x < -1.0f || std::abs(a.y - b.y) > 30.0f) continue;  // Gross mismatches.
    dv.push_back(std::abs(a.y - b.y));
  }
  *count = static_cast<int>(dv.size());
  if (dv.empty()) return 1e9;
  std::nth_element(dv.begin(), dv.begin() + static_cast<std::ptrdiff_t>(dv.size() / 2), dv.end());
  return dv[dv.size() / 2];
}

TEST(StereoRectifier, EurocPairsShareRowsAfterRectification) {
  FIELDSLAM_REQUIRE_SHARED_DATA("euroc_v101_excerpt/mav0");
  const auto sequence = test::LoadEuroc(fieldslam::test::SharedDataPath("euroc_v101_excerpt"));
  ASSERT_FALSE(sequence.frames.empty());
  const StereoRectifier rectifier(sequence.calibration);
  ASSERT_TRUE(rectifier.remaps());
  const auto& cam = rectifier.camera();
  std::printf("rectified EuRoC camera: fx %.2f fy %.2f cx %.2f cy %.2f baseline %.4f m\n", cam.fx,
              cam.fy, cam.cx, cam.cy, cam.baseline_m);
  EXPECT_NEAR(cam.baseline_m, 0.110, 0.002);  // EuRoC's stereo baseline is ~11 cm.
  const auto& frame = sequence.frames.front();
  int raw_count = 0, rect_count = 0;
  const double raw = MedianRowDifference(AsMat(frame.left), AsMat(frame.right), &raw_count);
  const auto pair = rectifier.Rectify(frame);
  const double rect = MedianRowDifference(pair.left, pair.right, &rect_count);
  std::printf("median |v_left - v_right|: recorded %.2f px (%d matches), rectified %.2f px (%d)\n",
              raw, raw_count, rect, rect_count);
  EXPECT_GE(rect_count, 100);
  EXPECT_LT(rect, 0.5);
  EXPECT_GT(raw, 2.0 * rect);
  // The rectified left camera is a small rotation of the recorded one.
  const double angle_deg = core::AngleOf(rectifier.T_left_rectified().rotation) * 180.0 / M_PI;
  std::printf("rectified left camera rotated %.2f deg from the recorded one\n", angle_deg);
  EXPECT_LT(angle_deg, 3.0);
}

TEST(StereoRectifier, KittiPassesThrough) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/sequences/06");
  const auto sequence = test::LoadKitti(fieldslam::test::SharedDataPath("kitti06_stereo"), "06");
  const StereoRectifier rectifier(sequence.calibration);
  EXPECT_FALSE(rectifier.remaps());
  EXPECT_NEAR(rectifier.camera().fx, 707.0912, 1e-9);
  EXPECT_NEAR(rectifier.camera().baseline_m, 379.8145 / 707.0912, 1e-6);
  const auto pair = rectifier.Rectify(sequence.frames.front());
  EXPECT_EQ(pair.left.data, sequence.frames.front().left.pixels.data());  // No copy.
}

}  // namespace
}  // namespace fieldslam::frontends::visual
