#include "factors/stereo_reprojection_factor.hpp"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <random>

#include "factors/pose_manifold.hpp"
#include "test/support/jacobian_check.hpp"
#include "test/support/random_states.hpp"

namespace fieldslam::factors {
namespace {

StereoCamera EurocLikeCamera() { return StereoCamera{458.0, 457.0, 367.0, 248.0, 0.11}; }

// A scene: anchor and target keyframes a few decimetres apart, a landmark in front of both.
struct Scene {
  core::SE3 T_w_a, T_w_t, T_b_c;
  Eigen::Vector3d p_world;
  Eigen::Vector2d bearing;      // in the anchor's left camera
  double inverse_depth = 0.0;   // in the anchor's left camera
  Eigen::Vector3d observation;  // (u_l, v, u_r) in the target
};

Scene MakeScene(std::mt19937& rng) {
  Scene s;
  s.T_b_c = core::SE3(core::ExpSO3(Eigen::Vector3d(-1.2, 0.05, -1.5)),
                      Eigen::Vector3d(-0.02, -0.06, 0.01));
  s.T_w_a = test::RandomPose(rng, 3.0);
  s.T_w_t =
      s.T_w_a * core::SE3(core::ExpSO3(test::RandomVector(rng, 0.1)), test::RandomVector(rng, 0.3));
  const Eigen::Vector3d p_ca(0.4 * (test::RandomVector(rng, 1.0).x()),
                             0.3 * (test::RandomVector(rng, 1.0).y()), 4.0);
  s.p_world = s.T_w_a * (s.T_b_c * p_ca);
  s.bearing = p_ca.head<2>() / p_ca.z();
  s.inverse_depth = 1.0 / p_ca.z();
  const Eigen::Vector3d p_ct = (s.T_w_t * s.T_b_c).Inverse() * s.p_world;
  const StereoCamera cam = EurocLikeCamera();
  s.observation << cam.fx * p_ct.x() / p_ct.z() + cam.cx, cam.fy * p_ct.y() / p_ct.z() + cam.cy,
      cam.fx * (p_ct.x() - cam.baseline_m) / p_ct.z() + cam.cx;
  return s;
}

struct SceneBlocks {
  std::array<double, 7> anchor, target, extrinsics;
  std::array<double, 3> landmark;  // bearing x/z, y/z, inverse depth
  double& rho() { return landmark[2]; }
  std::vector<double*> Pointers() {
    return {anchor.data(), target.data(), extrinsics.data(), landmark.data()};
  }
};

SceneBlocks BlocksOf(const Scene& s) {
  SceneBlocks b;
  PackPose(s.T_w_a, b.anchor.data());
  PackPose(s.T_w_t, b.target.data());
  PackPose(s.T_b_c, b.extrinsics.data());
  b.landmark = {s.bearing.x(), s.bearing.y(), s.inverse_depth};
  return b;
}

TEST(StereoReprojectionFactor, ZeroAtTheTruth) {
  std::mt19937 rng(41);
  for (int trial = 0; trial < 5; ++trial) {
    const Scene s = MakeScene(rng);
    std::unique_ptr<ceres::CostFunction> cost(StereoReprojectionFactor::Create(
        s.observation, EurocLikeCamera(), Eigen::Matrix3d::Identity()));
    SceneBlocks b = BlocksOf(s);
    Eigen::Vector3d r;
    ASSERT_TRUE(cost->Evaluate(b.Pointers().data(), r.data(), nullptr));
    EXPECT_LT(r.norm(), 1e-9);
  }
}

TEST(StereoReprojectionFactor, JacobiansMatchNumericAtRandomPoints) {
  std::mt19937 rng(43);
  const PoseManifold manifold;
  for (int trial = 0; trial < 8; ++trial) {
    const Scene s = MakeScene(rng);
    std::unique_ptr<ceres::CostFunction> cost(StereoReprojectionFactor::Create(
        s.observation, EurocLikeCamera(), Eigen::Matrix3d::Identity() / 1.5));
    Scene perturbed = s;
    perturbed.T_w_t = s.T_w_t * core::SE3(core::ExpSO3(test::RandomVector(rng, 0.02)),
                                          test::RandomVector(rng, 0.05));
    perturbed.T_b_c = s.T_b_c * core::SE3(core::ExpSO3(test::RandomVector(rng, 0.01)),
                                          test::RandomVector(rng, 0.01));
    perturbed.inverse_depth *= 1.2;
    perturbed.bearing += Eigen::Vector2d(0.01, -0.02);
    SceneBlocks b = BlocksOf(perturbed);
    test::JacobianCheckOptions check;
    check.tolerance = 1e-6;
    EXPECT_TRUE(test::CheckJacobians(*cost, b.Pointers(),
                                     {&manifold, &manifold, &manifold, nullptr}, check))
        << "trial " << trial;
  }
}

// With the extrinsics held constant (their Jacobian not asked for), the analytic Jacobians of the
// poses and the landmark equal autodiff's.
TEST(StereoReprojectionFactor, AnalyticJacobiansMatchAutoDiffWithConstantExtrinsics) {
  std::mt19937 rng(53);
  const PoseManifold manifold;
  for (int trial = 0; trial < 20; ++trial) {
    const Scene s = MakeScene(rng);
    Eigen::Matrix3d S = Eigen::Matrix3d::Identity() / 1.5;
    S(0, 2) = 0.1;  // a correlated information, as the window may hand it
    std::unique_ptr<ceres::CostFunction> analytic(
        StereoReprojectionFactor::Create(s.observation, EurocLikeCamera(), S));
    std::unique_ptr<ceres::CostFunction> autodiff(
        StereoReprojectionFactor::CreateAutoDiff(s.observation, EurocLikeCamera(), S));
    Scene perturbed = s;
    perturbed.T_w_a = s.T_w_a * core::SE3(core::ExpSO3(test::RandomVector(rng, 0.03)),
                                          test::RandomVector(rng, 0.05));
    perturbed.T_w_t = s.T_w_t * core::SE3(core::ExpSO3(test::RandomVector(rng, 0.03)),
                                          test::RandomVector(rng, 0.05));
    perturbed.inverse_depth *= 0.7 + 0.6 * (trial % 5) / 4.0;
    perturbed.bearing += 0.02 * test::RandomVector(rng, 1.0).head<2>();
    SceneBlocks b = BlocksOf(perturbed);
    std::array<double, 21> ja{}, jb{}, ta{}, tb{};
    std::array<double, 9> da{}, db{};
    double* jacobians_a[4] = {ja.data(), ta.data(), nullptr, da.data()};
    double* jacobians_b[4] = {jb.data(), tb.data(), nullptr, db.data()};
    Eigen::Vector3d ra, rb;
    ASSERT_TRUE(analytic->Evaluate(b.Pointers().data(), ra.data(), jacobians_a));
    ASSERT_TRUE(autodiff->Evaluate(b.Pointers().data(), rb.data(), jacobians_b));
    EXPECT_LT((ra - rb).norm(), 1e-9) << "trial " << trial;
    // Ambient Jacobians may differ along the quaternion's norm; compare them in the tangent.
    const auto tangent = [&manifold](const std::array<double, 21>& J, const double* pose) {
      Eigen::Matrix<double, 7, 6, Eigen::RowMajor> P;
      manifold.PlusJacobian(pose, P.data());
      return (Eigen::Map<const Eigen::Matrix<double, 3, 7, Eigen::RowMajor>>(J.data()) * P).eval();
    };
    const double scale = std::max(1.0, tangent(jb, b.anchor.data()).cwiseAbs().maxCoeff());
    EXPECT_LT((tangent(ja, b.anchor.data()) - tangent(jb, b.anchor.data())).cwiseAbs().maxCoeff(),
              1e-9 * scale)
        << "anchor, trial " << trial;
    EXPECT_LT((tangent(ta, b.target.data()) - tangent(tb, b.target.data())).cwiseAbs().maxCoeff(),
              1e-9 * scale)
        << "target, trial " << trial;
    for (int i = 0; i < 9; ++i)
      EXPECT_NEAR(da[i], db[i], 1e-9 * std::max(1.0, std::abs(db[i])))
          << "landmark, trial " << trial;
  }
}

TEST(StereoReprojectionFactor, FailsBehindTheCamera) {
  std::mt19937 rng(47);
  const Scene s = MakeScene(rng);
  std::unique_ptr<ceres::CostFunction> cost(StereoReprojectionFactor::Create(
      s.observation, EurocLikeCamera(), Eigen::Matrix3d::Identity()));
  SceneBlocks b = BlocksOf(s);
  b.rho() = -1.0;  // the point is 1 m behind the anchor camera, hence behind the target's too
  Eigen::Vector3d r;
  EXPECT_FALSE(cost->Evaluate(b.Pointers().data(), r.data(), nullptr));
}

// The anchor's own observation and one more keyframe's fix the landmark: from a wrong bearing
// and half the inverse depth the solve recovers both, the extrinsics untouched.
TEST(StereoReprojectionFactor, RecoversTheLandmarkWithExtrinsicsHeldConstant) {
  std::mt19937 rng(53);
  ceres::Problem problem;
  const Scene s0 = MakeScene(rng);
  SceneBlocks b = BlocksOf(s0);
  const std::array<double, 3> truth = b.landmark;
  b.landmark = {truth[0] + 0.01, truth[1] - 0.015, 0.5 * truth[2]};
  problem.AddParameterBlock(b.anchor.data(), 7, new PoseManifold);
  problem.AddParameterBlock(b.target.data(), 7, new PoseManifold);
  problem.AddParameterBlock(b.extrinsics.data(), 7, new PoseManifold);
  problem.AddResidualBlock(StereoReprojectionFactor::Create(s0.observation, EurocLikeCamera(),
                                                            Eigen::Matrix3d::Identity()),
                           nullptr, b.Pointers());
  const StereoCamera cam = EurocLikeCamera();
  const Eigen::Vector3d anchor_observation(
      cam.fx * truth[0] + cam.cx, cam.fy * truth[1] + cam.cy,
      cam.fx * (truth[0] - truth[2] * cam.baseline_m) + cam.cx);
  problem.AddResidualBlock(
      StereoAnchorFactor::Create(anchor_observation, cam, Eigen::Matrix3d::Identity()), nullptr,
      b.landmark.data());
  problem.SetParameterBlockConstant(b.anchor.data());
  problem.SetParameterBlockConstant(b.target.data());
  problem.SetParameterBlockConstant(b.extrinsics.data());
  const std::array<double, 7> extrinsics_before = b.extrinsics;
  ceres::Solver::Options options;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(b.landmark[i], truth[i], 1e-8) << summary.BriefReport();
  EXPECT_EQ(b.extrinsics, extrinsics_before);
}

TEST(StereoAnchorFactor, JacobianMatchesNumeric) {
  const StereoCamera cam = EurocLikeCamera();
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity() / 0.7;
  S(2, 0) = 0.2;
  std::unique_ptr<ceres::CostFunction> cost(
      StereoAnchorFactor::Create(Eigen::Vector3d(310.0, 200.0, 300.0), cam, S));
  std::array<double, 3> landmark{0.1, -0.2, 0.3};
  EXPECT_TRUE(test::CheckJacobians(*cost, {landmark.data()}, {}));
}

}  // namespace
}  // namespace fieldslam::factors
