// ImuFrontend's initialization: a still window at the start of the data is a still start
// (zero velocity, the window's gyro bias); a still-looking window that follows motion (cruise
// at constant velocity) is not, since an IMU cannot tell it from rest.
#include "frontends/imu/imu_frontend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "test/support/recording_context.hpp"

namespace fieldslam::frontends::imu {
namespace {

constexpr double kRate = 200.0;
constexpr double kG = 9.81;

/// Level body; `motion(t)` gives the horizontal acceleration (world = body axes) and the yaw
/// rate, noise-free. The specific force is a + g up.
std::vector<core::ImuSample> Samples(double duration_s, double gyro_bias_z,
                                     const std::function<Eigen::Vector4d(double)>& motion) {
  std::vector<core::ImuSample> out;
  for (int k = 0; k <= static_cast<int>(duration_s * kRate); ++k) {
    const double t = k / kRate;
    const Eigen::Vector4d m = motion(t);  // ax, ay, az, yaw rate
    core::ImuSample s;
    s.stamp_ns = core::FromSeconds(100.0 + t);
    s.accel = Eigen::Vector3d(m[0], m[1], m[2] + kG);
    s.gyro = Eigen::Vector3d(0.0, 0.0, m[3] + gyro_bias_z);
    out.push_back(s);
  }
  return out;
}

TEST(ImuFrontend, AStillWindowAtTheStartIsAStillStart) {
  ImuFrontend frontend(ImuOptions{});
  fieldslam::test::RecordingContext ctx;
  for (const auto& s : Samples(1.5, 0.004, [](double) { return Eigen::Vector4d::Zero(); }))
    frontend.Consume(s, ctx);
  ASSERT_TRUE(frontend.ReadyToStart());
  EXPECT_NEAR(frontend.InitialState()->gyro_bias.z(), 0.004, 1e-9);
  EXPECT_LE(frontend.InitialVelocitySigma(), 0.1);
  EXPECT_EQ(frontend.Diagnostics().at("static_init"), 1.0);
}

TEST(ImuFrontend, AStillLookingWindowAfterMotionLeavesTheVelocityUnknown) {
  // 2 s of take-off (a 1 Hz sway of 1 m/s^2), then a straight cruise at constant speed: the
  // IMU reads gravity and its gyro bias, as it would at rest.
  ImuFrontend frontend(ImuOptions{});
  fieldslam::test::RecordingContext ctx;
  const auto samples = Samples(4.0, 0.003, [](double t) {
    return Eigen::Vector4d(t < 2.0 ? std::sin(2.0 * M_PI * t) : 0.0, 0.0, 0.0, 0.0);
  });
  for (const auto& s : samples) frontend.Consume(s, ctx);
  ASSERT_TRUE(frontend.ReadyToStart());
  // The velocity is not held at zero; the window's mean rate is the gyro bias.
  EXPECT_GE(frontend.InitialVelocitySigma(), 10.0);
  EXPECT_NEAR(frontend.InitialState()->gyro_bias.z(), 0.003, 1e-9);
  EXPECT_EQ(frontend.Diagnostics().at("static_init"), 0.0);
  bool warned = false;
  for (const auto& r : ctx.logger->records())
    warned = warned || r.message.find("after motion") != std::string::npos;
  EXPECT_TRUE(warned);
}

// The still start's gyro bias is known to the standard error of the window's mean rate: a
// white-noise gyro at the configured density gives about density / sqrt(window) per axis, far
// below the estimator's default prior (5e-3 rad/s). After motion nothing is claimed.
TEST(ImuFrontend, AStillStartReportsTheStandardErrorOfItsGyroBias) {
  ImuOptions options;
  ImuFrontend frontend(options);
  fieldslam::test::RecordingContext ctx;
  std::mt19937 rng(12345);
  std::normal_distribution<double> noise(0.0, options.gyro_noise_density * std::sqrt(kRate));
  for (auto s : Samples(1.5, 0.004, [](double) { return Eigen::Vector4d::Zero(); })) {
    for (int i = 0; i < 3; ++i) s.gyro[i] += noise(rng);
    frontend.Consume(s, ctx);
  }
  ASSERT_TRUE(frontend.ReadyToStart());
  ASSERT_TRUE(frontend.InitialGyroBiasSigma().has_value());
  const double expected = options.gyro_noise_density / std::sqrt(options.static_init_window_s);
  EXPECT_GT(*frontend.InitialGyroBiasSigma(), 0.7 * expected);
  EXPECT_LT(*frontend.InitialGyroBiasSigma(), 1.5 * expected);
  EXPECT_NEAR(frontend.InitialState()->gyro_bias.z(), 0.004, 5.0 * expected);

  ImuFrontend moving(options);
  const auto samples = Samples(4.0, 0.003, [](double t) {
    return Eigen::Vector4d(t < 2.0 ? std::sin(2.0 * M_PI * t) : 0.0, 0.0, 0.0, 0.0);
  });
  for (const auto& s : samples) moving.Consume(s, ctx);
  ASSERT_TRUE(moving.ReadyToStart());
  EXPECT_FALSE(moving.InitialGyroBiasSigma().has_value());
}

}  // namespace
}  // namespace fieldslam::frontends::imu
