// Stereo matching: subpixel disparity on a synthetic shifted texture, agreement with OpenCV's
// semi-global matcher on a real KITTI pair (kitti_stereo_excerpt, the slambook2 pair), and
// features spread over the image by the grid bucketing.
#include "frontends/visual/stereo_matcher.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "frontends/visual/orb_extractor.hpp"
#include "test/support/data.hpp"

namespace fieldslam::frontends::visual {
namespace {

cv::Mat Texture(int width, int height, unsigned seed) {
  cv::Mat noise(height / 4, width / 4, CV_8UC1), img;
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::resize(noise, img, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.8);
  return img;
}

TEST(StereoMatcher, SubpixelDisparityOfAShiftedTexture) {
  const cv::Mat left = Texture(640, 480, 3);
  const double shift = 12.4;
  cv::Mat right;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1.0, 0.0, -shift, 0.0, 1.0, 0.0);
  cv::warpAffine(left, right, M, left.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  const RectifiedCamera camera{500.0, 500.0, 320.0, 240.0, 0.1, 640, 480};
  const FeatureOptions fo;
  const OrbExtractor extractor(fo);
  const StereoMatcher matcher(StereoMatchOptions{}, camera, extractor);
  const auto fl = extractor.Extract(left);
  const auto fr = extractor.Extract(right);
  const auto stereo = matcher.Match(fl, fr, left, right);
  std::vector<double> errors;
  for (std::size_t i = 0; i < fl.size(); ++i) {
    if (!stereo.Has(i) || fl.keypoints[i].pt.x < shift + 30) continue;
    errors.push_back(std::abs(fl.keypoints[i].pt.x - stereo.u_right[i] - shift));
  }
  std::sort(errors.begin(), errors.end());
  ASSERT_FALSE(errors.empty());
  const double median = errors[errors.size() / 2];
  const double p90 = errors[errors.size() * 9 / 10];
  std::printf(
      "synthetic shift %.1f px: %zu of %zu features matched, |disparity error| median "
      "%.3f px, 90 %% %.3f px, max %.3f px\n",
      shift, errors.size(), fl.size(), median, p90, errors.back());
  EXPECT_GE(errors.size(), fl.size() / 2);
  EXPECT_LT(median, 0.15);
  EXPECT_LT(p90, 0.5);
  // Depth from the disparity: z = fx b / d.
  for (std::size_t i = 0; i < fl.size(); ++i) {
    if (stereo.Has(i)) {
      EXPECT_NEAR(stereo.points[i].z(), 500.0 * 0.1 / shift, 0.2);
      break;
    }
  }
}

// Pixel locking: the texture shifted by d = 4.0 ... 4.9 px (a far point's disparity at KITTI's
// geometry); the median signed disparity error at each fraction, for both subpixel fits. The
// parabola suits squared costs: through SAD costs it pulls the estimate towards whole pixels
// (-0.056 px at 4.2 px, +0.054 px at 4.8 px). On this smooth texture the cost is rounder than
// a V, so the equiangular fit overshoots instead (+0.043 px at 4.3 px), by less.
TEST(StereoMatcher, EquiangularFitLocksLessToWholePixels) {
  const cv::Mat left = Texture(640, 480, 5);
  const RectifiedCamera camera{500.0, 500.0, 320.0, 240.0, 0.1, 640, 480};
  const OrbExtractor extractor(FeatureOptions{});
  const auto fl = extractor.Extract(left);
  double worst[2] = {0.0, 0.0};
  for (int fit = 0; fit < 2; ++fit) {
    StereoMatchOptions options;
    options.max_depth_m = 0.0;  // no depth cut: disparities of 4 px are kept
    options.subpixel_fit = fit == 0 ? "parabola" : "equiangular";
    const StereoMatcher matcher(options, camera, extractor);
    std::printf("%-11s median signed error by shift:", options.subpixel_fit.c_str());
    for (int tenth = 0; tenth < 10; ++tenth) {
      const double shift = 4.0 + 0.1 * tenth;
      cv::Mat right;
      const cv::Mat M = (cv::Mat_<double>(2, 3) << 1.0, 0.0, -shift, 0.0, 1.0, 0.0);
      cv::warpAffine(left, right, M, left.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
      const auto stereo = matcher.Match(fl, extractor.Extract(right), left, right);
      std::vector<double> errors;
      for (std::size_t i = 0; i < fl.size(); ++i) {
        if (!stereo.Has(i) || fl.keypoints[i].pt.x < shift + 30) continue;
        errors.push_back(fl.keypoints[i].pt.x - stereo.u_right[i] - shift);
      }
      ASSERT_GE(errors.size(), fl.size() / 4) << options.subpixel_fit << " shift " << shift;
      std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
      const double median = errors[errors.size() / 2];
      worst[fit] = std::max(worst[fit], std::abs(median));
      std::printf(" %.1f: %+.3f", shift, median);
    }
    std::printf(" px; worst %.3f px\n", worst[fit]);
  }
  EXPECT_LT(worst[1], worst[0]);
  EXPECT_LT(worst[1], 0.05);
}

TEST(StereoMatcher, AgreesWithSemiGlobalMatchingOnAKittiPair) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti_stereo_excerpt/stereo_pair/left.png");
  const cv::Mat left =
      cv::imread(fieldslam::test::SharedDataPath("kitti_stereo_excerpt/stereo_pair/left.png"),
                 cv::IMREAD_GRAYSCALE);
  const cv::Mat right =
      cv::imread(fieldslam::test::SharedDataPath("kitti_stereo_excerpt/stereo_pair/right.png"),
                 cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left.empty());
  ASSERT_EQ(left.size(), right.size());
  // The intrinsics slambook2 gives for this pair (SOURCE.md).
  const RectifiedCamera camera{718.856, 718.856, 607.1928, 185.2157, 0.573, left.cols, left.rows};
  const OrbExtractor extractor(FeatureOptions{});
  const StereoMatcher matcher(StereoMatchOptions{}, camera, extractor);
  const auto fl = extractor.Extract(left);
  const auto fr = extractor.Extract(right);
  const auto stereo = matcher.Match(fl, fr, left, right);

  // Independent dense reference: OpenCV's SGBM (fixed-point disparity, 1/16 px).
  auto sgbm = cv::StereoSGBM::create(0, 128, 7, 8 * 49, 32 * 49, 1, 0, 10, 100, 2,
                                     cv::StereoSGBM::MODE_SGBM);
  cv::Mat dense;
  sgbm->compute(left, right, dense);
  int compared = 0, within_1px = 0;
  std::vector<double> depth;
  for (std::size_t i = 0; i < fl.size(); ++i) {
    if (!stereo.Has(i)) continue;
    depth.push_back(stereo.points[i].z());
    const int u = static_cast<int>(std::lround(fl.keypoints[i].pt.x));
    const int v = static_cast<int>(std::lround(fl.keypoints[i].pt.y));
    const short d16 = dense.at<short>(v, u);
    if (d16 <= 0) continue;
    ++compared;
    const double ours = fl.keypoints[i].pt.x - stereo.u_right[i];
    within_1px += std::abs(ours - d16 / 16.0) <= 1.0 ? 1 : 0;
  }
  std::sort(depth.begin(), depth.end());
  // Spread: occupied cells of an 8 x 4 grid over the image.
  bool cells[4][8] = {};
  for (const auto& k : fl.keypoints) {
    cells[std::min(3, static_cast<int>(k.pt.y * 4.0f / static_cast<float>(left.rows)))]
         [std::min(7, static_cast<int>(k.pt.x * 8.0f / static_cast<float>(left.cols)))] = true;
  }
  int occupied = 0;
  for (const auto& row : cells) occupied += static_cast<int>(std::count(row, row + 8, true));
  std::printf(
      "KITTI pair %dx%d: %zu features (%d of 32 cells), %d stereo matches, depth "
      "median %.1f m (%.1f - %.1f m); %d of %d compared within 1 px of SGBM (%.1f %%)\n",
      left.cols, left.rows, fl.size(), occupied, stereo.count, depth[depth.size() / 2],
      depth.front(), depth.back(), within_1px, compared, 100.0 * within_1px / compared);
  // Signed disparity error against SGBM at small disparity (< 10 px, far points), per fit and
  // without the depth cut: a subpixel bias would show as a median offset. (SGBM interpolates
  // its own costs; the comparison tells the two apart, not which is right.)
  for (const char* fit : {"parabola", "equiangular"}) {
    StereoMatchOptions far_options;
    far_options.max_depth_m = 0.0;
    far_options.subpixel_fit = fit;
    const auto far = StereoMatcher(far_options, camera, extractor).Match(fl, fr, left, right);
    std::vector<double> signed_small;
    for (std::size_t i = 0; i < fl.size(); ++i) {
      if (!far.Has(i)) continue;
      const short d16 = dense.at<short>(static_cast<int>(std::lround(fl.keypoints[i].pt.y)),
                                        static_cast<int>(std::lround(fl.keypoints[i].pt.x)));
      const double ours = fl.keypoints[i].pt.x - far.u_right[i];
      if (d16 <= 0 || ours >= 10.0 || std::abs(ours - d16 / 16.0) > 1.0) continue;
      signed_small.push_back(ours - d16 / 16.0);
    }
    ASSERT_FALSE(signed_small.empty());
    std::nth_element(signed_small.begin(), signed_small.begin() + signed_small.size() / 2,
                     signed_small.end());
    std::printf("%s, disparity < 10 px: %zu compared, median signed error %+.3f px to SGBM\n", fit,
                signed_small.size(), signed_small[signed_small.size() / 2]);
  }
  EXPECT_GE(stereo.count, 200);
  EXPECT_GE(occupied, 28);
  EXPECT_GE(compared, 150);
  EXPECT_GE(within_1px, 0.9 * compared);
  EXPECT_GE(depth.front(), StereoMatchOptions{}.min_depth_m);
  EXPECT_LE(depth.back(), StereoMatchOptions{}.max_depth_m);
}

}  // namespace
}  // namespace fieldslam::frontends::visual
