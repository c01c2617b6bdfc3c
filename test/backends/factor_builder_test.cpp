// Factors the estimator builds from frontend measurements (backends/factor_builder.hpp).
#include "backends/factor_builder.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace fieldslam::backends {
namespace {

/// [t q] parameters of a pose (quaternion x, y, z, w).
std::vector<double> Params(const core::SE3& T) {
  const Eigen::Quaterniond q = T.rotation.normalized();
  return {T.translation.x(), T.translation.y(), T.translation.z(), q.x(), q.y(), q.z(), q.w()};
}

TEST(FactorBuilder, AnAnchoredRelativePoseIsTheRelativeFactorWithTheEarlierPoseHeld) {
  // A loop closure from a keyframe that left the window enters it as a prior on the later
  // keyframe: its cost must equal the relative factor's with the earlier pose at its estimate.
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const auto random_pose = [&](double scale) {
    core::Vector6d xi;
    for (int i = 0; i < 6; ++i) xi(i) = n(rng) * (i < 3 ? scale : 0.5);
    return core::ExpSE3(xi);
  };
  for (int trial = 0; trial < 20; ++trial) {
    core::RelativePoseConstraint c;
    c.from_ns = 1;
    c.to_ns = 2;
    c.T_from_to = random_pose(3.0);
    core::Matrix6d L = core::Matrix6d::Random();
    c.information = L * L.transpose() + core::Matrix6d::Identity();
    const core::SE3 T_a = random_pose(20.0);
    const core::SE3 T_b = T_a * c.T_from_to * random_pose(0.1);  // near the measurement
    const WindowFactor relative = MakeRelativePoseFactor(c, 0, 1);
    const WindowFactor anchored = MakeAnchoredRelativePoseFactor(c, T_a, 1);
    ASSERT_EQ(anchored.blocks.size(), 1u);
    const std::vector<double> a = Params(T_a), b = Params(T_b);
    const double* both[] = {a.data(), b.data()};
    const double* one[] = {b.data()};
    std::vector<double> r_rel(6), r_anc(6);
    ASSERT_TRUE(relative.cost->Evaluate(both, r_rel.data(), nullptr));
    ASSERT_TRUE(anchored.cost->Evaluate(one, r_anc.data(), nullptr));
    double cost_rel = 0.0, cost_anc = 0.0;
    for (int i = 0; i < 6; ++i) {
      cost_rel += r_rel[i] * r_rel[i];
      cost_anc += r_anc[i] * r_anc[i];
    }
    EXPECT_NEAR(cost_rel, cost_anc, 1e-9 * (1.0 + cost_rel));
    EXPECT_GT(cost_rel, 0.0);
  }
}

}  // namespace
}  // namespace fieldslam::backends
