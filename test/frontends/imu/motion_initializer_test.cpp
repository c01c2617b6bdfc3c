#include "frontends/imu/motion_initializer.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "frontends/imu/imu_preintegrator.hpp"
#include "test/support/imu_simulator.hpp"

namespace fieldslam::frontends::imu {
namespace {

// Keyframes every 0.5 s over 3 s, their poses given by an odometry in a frame that is yawed,
// tilted and shifted from the world; IMU integrated with a zero gyro bias estimate.
struct KeyframeScene {
  std::vector<core::SE3> T_odom_body;
  std::vector<core::PreintegratedImu> imu;
  std::vector<core::NavState> keyframes;
  core::SE3 T_odom_world;
  core::ImuBias bias;
};

KeyframeScene MakeSetup(double odometry_scale = 1.0) {
  test::ImuSimOptions s;
  s.duration_s = 3.0;
  s.bias.gyro = Eigen::Vector3d(0.004, -0.003, 0.005);
  s.bias.accel = Eigen::Vector3d(0.05, -0.02, 0.03);
  s.gyro_noise_density = 1.7e-4;
  s.accel_noise_density = 2e-3;
  const test::ImuSimulation sim = test::SimulateImu(s);
  KeyframeScene setup;
  setup.bias = s.bias;
  setup.T_odom_world =
      core::SE3(core::ExpSO3(Eigen::Vector3d(0.1, -0.2, 1.3)), Eigen::Vector3d(5.0, -3.0, 1.0));
  for (std::size_t k = 0; k < sim.truth.size(); k += 100) setup.keyframes.push_back(sim.truth[k]);
  for (const core::NavState& kf : setup.keyframes) {
    core::SE3 T = setup.T_odom_world * kf.T_world_body;
    T.translation *= odometry_scale;
    setup.T_odom_body.push_back(T);
  }
  const core::ImuBias estimate{Eigen::Vector3d::Zero(), s.bias.accel};
  for (std::size_t k = 0; k + 1 < setup.keyframes.size(); ++k) {
    setup.imu.push_back(Preintegrate(sim.samples, setup.keyframes[k].stamp_ns,
                                     setup.keyframes[k + 1].stamp_ns, estimate, ImuOptions{}));
  }
  return setup;
}

TEST(MotionInitializer, RecoversGravityVelocitiesAndGyroBias) {
  const KeyframeScene setup = MakeSetup();
  ASSERT_EQ(setup.T_odom_body.size(), 7u);
  const MotionInitResult r =
      MotionInitializer(ImuOptions{}).Initialize(setup.T_odom_body, setup.imu);
  ASSERT_TRUE(r.success) << r.reason;
  EXPECT_LT(r.residual_rms, 0.005);
  const Eigen::Vector3d g_odom = setup.T_odom_world.rotation * Eigen::Vector3d(0, 0, -9.81);
  EXPECT_LT((r.gravity_odom - g_odom).norm(), 0.02) << r.gravity_odom.transpose();
  EXPECT_NEAR(r.unconstrained_gravity_norm, 9.81, 0.05);
  EXPECT_LT((r.bias.gyro - setup.bias.gyro).norm(), 5e-4) << r.bias.gyro.transpose();
  ASSERT_EQ(r.velocities_odom.size(), setup.keyframes.size());
  for (std::size_t k = 0; k < setup.keyframes.size(); ++k) {
    const Eigen::Vector3d v_odom = setup.T_odom_world.rotation * setup.keyframes[k].v_world;
    EXPECT_LT((r.velocities_odom[k] - v_odom).norm(), 0.02) << k;
  }
  // R_world_odom takes the odometry's gravity to -z.
  EXPECT_LT((r.R_world_odom * r.gravity_odom - Eigen::Vector3d(0, 0, -9.81)).norm(), 1e-9);
}

TEST(MotionInitializer, RejectsAWrongScaleAndTooFewKeyframes) {
  const KeyframeScene scaled = MakeSetup(2.0);  // a monocular-like scale error
  const MotionInitResult r =
      MotionInitializer(ImuOptions{}).Initialize(scaled.T_odom_body, scaled.imu);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.reason.find("residual RMS"), std::string::npos) << r.reason;

  const KeyframeScene setup = MakeSetup();
  const std::vector<core::SE3> few(setup.T_odom_body.begin(), setup.T_odom_body.begin() + 3);
  const std::vector<core::PreintegratedImu> few_imu(setup.imu.begin(), setup.imu.begin() + 2);
  EXPECT_FALSE(MotionInitializer(ImuOptions{}).Initialize(few, few_imu).success);
  EXPECT_THROW(MotionInitializer(ImuOptions{}).Initialize(few, setup.imu), core::Error);
}

}  // namespace
}  // namespace fieldslam::frontends::imu
