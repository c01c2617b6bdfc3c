// StereoOdometry on bad input and its contract: unusable frames are skipped with a reason, a
// black or noise frame is lost and the next good frame re-bootstraps the map with the
// trajectory bridged by constant velocity; a caller's prediction is used; the information
// matrix is that of the measured relative pose; the options load from a `visual:` section.
#include "frontends/visual/stereo_odometry.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include "core/config.hpp"
#include "core/error.hpp"
#include "io/trajectory_io.hpp"
#include "test/frontends/visual/visual_test_support.hpp"
#include "test/support/data.hpp"

namespace fieldslam::frontends::visual {
namespace {

core::ImageU8 Filled(int w, int h, std::uint8_t value) {
  return {w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w * h), value)};
}

core::ImageU8 Noise(int w, int h, unsigned seed) {
  core::ImageU8 image = Filled(w, h, 0);
  cv::Mat mat(h, w, CV_8UC1, image.pixels.data());
  cv::RNG rng(seed);
  rng.fill(mat, cv::RNG::UNIFORM, 0, 256);
  return image;
}

TEST(StereoOdometry, SkipsUnusableFramesWithAReason) {
  auto logger = std::make_shared<core::MemoryLogger>();
  StereoOdometry odometry(test::SmallRig(), {}, logger);
  core::StereoFrame frame;
  frame.stamp_ns = 100;
  frame.index = 3;
  frame.left_path = "image_0/000003.png";
  frame.right = Filled(320, 240, 0);
  auto r = odometry.Track(frame);
  EXPECT_EQ(r.status, TrackingStatus::kSkipped);
  EXPECT_NE(r.note.find("left image is empty (image_0/000003.png)"), std::string::npos) << r.note;
  EXPECT_TRUE(logger->Contains("frame 3 (stamp 100 ns) skipped: left image is empty"));
  frame.left = Filled(320, 240, 0);
  frame.right = Filled(160, 240, 0);
  r = odometry.Track(frame);
  EXPECT_EQ(r.status, TrackingStatus::kSkipped);
  EXPECT_NE(r.note.find("left image 320x240 and right image 160x240 differ"), std::string::npos)
      << r.note;
  frame.left = frame.right = Filled(640, 480, 0);
  r = odometry.Track(frame);
  EXPECT_NE(r.note.find("calibration is for 320x240"), std::string::npos) << r.note;
  // A usable but featureless frame: lost before any map exists, the run goes on.
  frame.left = frame.right = Filled(320, 240, 0);
  r = odometry.Track(frame);
  EXPECT_EQ(r.status, TrackingStatus::kLost);
  EXPECT_NE(r.note.find("0 stereo points"), std::string::npos) << r.note;
  EXPECT_TRUE(r.information.isZero());
  EXPECT_EQ(r.diagnostics.features_left, 0);
}

TEST(StereoOdometry, LeavesOpenCvThreadsToTheApplication) {
  const int before = cv::getNumThreads();
  cv::setNumThreads(3);
  VisualOdometryOptions options;
  options.opencv_threads = 1;
  StereoOdometry odometry(test::SmallRig(), options);
  core::StereoFrame frame;
  frame.left = frame.right = Filled(320, 240, 0);
  odometry.Track(frame);
  EXPECT_EQ(cv::getNumThreads(), 3);  // Neither the constructor nor Track() changed it.
  ApplyOpenCvThreads(options);        // The application's call.
  EXPECT_EQ(cv::getNumThreads(), 1);
  cv::setNumThreads(before);
}

TEST(StereoOdometry, OptionsLoadFromAVisualSection) {
  VisualOdometryOptions options;
  core::LoadYamlText(
      "visual:\n  features:\n    num_features: 600\n  tracking:\n    min_inliers: 30\n",
      "test.yaml", {}, [&](core::ConfigVisitor& v) { v.Section("visual", options, "visual"); });
  EXPECT_EQ(options.features.num_features, 600);
  EXPECT_EQ(options.tracking.min_inliers, 30);
  EXPECT_EQ(options.stereo.max_hamming, 75);  // Untouched default.
  try {
    core::LoadYamlText("visual:\n  stereo:\n    max_hamin: 50\n", "typo.yaml", {},
                       [&](core::ConfigVisitor& v) { v.Section("visual", options, "visual"); });
    ADD_FAILURE() << "a typo was accepted";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kConfig);
    EXPECT_NE(std::string(e.what()).find("max_hamming"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(core::DescribeOptions(core::VisitOf(options)).empty());
}

class Kitti06 : public ::testing::Test {
 protected:
  void SetUp() override {
    FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/sequences/06");
    sequence_ = test::LoadKitti(fieldslam::test::SharedDataPath("kitti06_stereo"), "06");
    ground_truth_ =
        io::ReadKitti(fieldslam::test::SharedDataPath("kitti06_stereo/poses/06.txt")).poses;
    ASSERT_EQ(sequence_.frames.size(), ground_truth_.size());
  }
  core::SE3 Truth(std::size_t i) const {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topRows<3>() = ground_truth_[i];
    return core::SE3::FromMatrix(T);
  }
  test::StereoSequence sequence_;
  std::vector<io::Pose34> ground_truth_;
};

TEST_F(Kitti06, BlackAndNoiseFramesAreLostAndTheNextFrameRecovers) {
  auto frames = sequence_.frames;
  frames.resize(21);
  const int w = frames[0].left.width, h = frames[0].left.height;
  frames[6].left = frames[6].right = Filled(w, h, 0);
  frames[12].left = Noise(w, h, 1);
  frames[12].right = Noise(w, h, 2);
  StereoOdometry odometry(sequence_.calibration);
  StereoOdometry clean(sequence_.calibration);  // The same frames without the bad ones.
  double max_error = 0.0, max_clean_error = 0.0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto r = odometry.Track(frames[i]);
    const double error = (r.T_world_camera.translation - Truth(i).translation).norm();
    const double clean_error =
        (clean.Track(sequence_.frames[i]).T_world_camera.translation - Truth(i).translation).norm();
    max_error = std::max(max_error, error);
    max_clean_error = std::max(max_clean_error, clean_error);
    std::printf("frame %2zu %-13s error %.3f m (clean run %.3f m)  %s\n", i, ToString(r.status),
                error, clean_error, r.note.c_str());
    if (i == 0) {
      EXPECT_EQ(r.status, TrackingStatus::kInitialized);
    } else if (i == 6 || i == 12) {
      EXPECT_EQ(r.status, TrackingStatus::kLost) << i;
      EXPECT_FALSE(r.note.empty());
      EXPECT_TRUE(r.information.isZero());
    } else if (i == 7 || i == 13) {
      EXPECT_EQ(r.status, TrackingStatus::kReinitialized) << i;
      EXPECT_TRUE(r.is_keyframe);
      EXPECT_FALSE(r.observations.empty());
    } else {
      EXPECT_EQ(r.status, TrackingStatus::kOk) << i << ": " << r.note;
      // The relative pose after a recovery is measured again.
      const core::SE3 truth_rel = Truth(i - 1).Inverse() * Truth(i);
      EXPECT_LT((r.T_prev_curr.translation - truth_rel.translation).norm(), 0.06) << i;
    }
  }
  // Bridging by constant velocity keeps the trajectory within a few decimetres of the truth
  // over the 20 frames (24 m) despite two unmeasured frame pairs.
  std::printf(
      "largest position error over 21 frames with two bad frames: %.3f m (clean run "
      "%.3f m)\n",
      max_error, max_clean_error);
  EXPECT_LT(max_error, 0.5);
}

TEST_F(Kitti06, UsesTheCallersPrediction) {
  StereoOdometry odometry(sequence_.calibration);
  const Eigen::Vector3d offset(0.05, -0.03, 0.04);
  double max_error = 0.0;
  for (std::size_t i = 0; i < 15; ++i) {
    // The truth 5 cm off (the first prediction places the world), as an IMU might predict.
    core::SE3 predicted = Truth(i);
    predicted.translation += offset;
    const auto r = odometry.Track(sequence_.frames[i], predicted);
    EXPECT_LT((r.T_world_predicted.translation - predicted.translation).norm(), 1e-9);
    if (i == 0) {
      EXPECT_LT((r.T_world_camera.translation - predicted.translation).norm(), 1e-9);
      continue;
    }
    EXPECT_EQ(r.status, TrackingStatus::kOk);
    EXPECT_FALSE(r.diagnostics.wide_search);  // The prediction is good: no wide search.
    const core::SE3 truth_rel = Truth(i - 1).Inverse() * Truth(i);
    max_error = std::max(max_error, (r.T_prev_curr.translation - truth_rel.translation).norm());
  }
  std::printf("largest per-frame relative translation error with predictions: %.4f m\n", max_error);
  EXPECT_LT(max_error, 0.06);
}

TEST_F(Kitti06, InformationDescribesTheRelativePoseError) {
  StereoOdometry odometry(sequence_.calibration);
  std::vector<double> chi2, sigma_t_mm, error_t_mm;
  for (std::size_t i = 0; i < sequence_.frames.size(); ++i) {
    const auto r = odometry.Track(sequence_.frames[i]);
    if (r.status != TrackingStatus::kOk) continue;
    const Eigen::SelfAdjointEigenSolver<core::Matrix6d> eig(r.information);
    ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0) << "frame " << i;
    // xi with T_prev_curr(estimated) = T_prev_curr(true) * Exp(xi).
    const core::SE3 truth_rel = Truth(i - 1).Inverse() * Truth(i);
    const core::Vector6d xi = core::LogSE3(truth_rel.Inverse() * r.T_prev_curr);
    chi2.push_back(xi.dot(r.information * xi));
    const core::Matrix6d covariance = r.information.inverse();
    sigma_t_mm.push_back(1e3 * std::sqrt(covariance.topLeftCorner<3, 3>().trace()));
    error_t_mm.push_back(1e3 * xi.head<3>().norm());
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf(
      "relative pose: median translation error %.1f mm, median 1-sigma (from the "
      "information) %.1f mm, median chi2 %.1f (6 dof: 5.3 if consistent)\n",
      median(error_t_mm), median(sigma_t_mm), median(chi2));
  ASSERT_EQ(chi2.size(), 50u);
  // The information is of the right order: the errors are neither far beyond nor far below it.
  EXPECT_LT(median(chi2), 60.0);
  EXPECT_GT(median(chi2), 0.3);
}

}  // namespace
}  // namespace fieldslam::frontends::visual
