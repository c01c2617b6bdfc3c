// The sliding window's marginalization: exact on a linear problem, close to the full batch on
// a nonlinear one.
#include "backends/sliding_window.hpp"

#include <ceres/sized_cost_function.h>
#include <gtest/gtest.h>

#include <random>

#include "backends/factor_builder.hpp"
#include "core/error.hpp"

namespace fieldslam::backends {
namespace {

using Vector9 = Eigen::Matrix<double, 9, 1>;
using Matrix9 = Eigen::Matrix<double, 9, 9, Eigen::RowMajor>;

/// A linear residual r = A x_i + B x_j - c on two 9-vectors (speed-bias blocks).
class LinearPair final : public ceres::SizedCostFunction<9, 9, 9> {
 public:
  LinearPair(const Matrix9& A, const Matrix9& B, const Vector9& c) : A_(A), B_(B), c_(c) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    Eigen::Map<Vector9> res(r);
    res = A_ * Eigen::Map<const Vector9>(p[0]) + B_ * Eigen::Map<const Vector9>(p[1]) - c_;
    if (J != nullptr) {
      if (J[0] != nullptr) {
        Eigen::Map<Matrix9> J0(J[0]);
        J0 = A_;
      }
      if (J[1] != nullptr) {
        Eigen::Map<Matrix9> J1(J[1]);
        J1 = B_;
      }
    }
    return true;
  }

 private:
  Matrix9 A_, B_;
  Vector9 c_;
};

core::NavState Zero(core::Timestamp stamp) {
  core::NavState s;
  s.stamp_ns = stamp;
  return s;
}

WindowOptions Exact() {
  WindowOptions o;
  o.max_iterations = 50;
  o.max_solver_time_s = 100.0;
  o.linear_solver = "dense_qr";
  o.function_tolerance = 1e-15;
  return o;
}

TEST(SlidingWindow, MarginalizationIsExactOnALinearProblem) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const auto random9 = [&] {
    Matrix9 M;
    for (int i = 0; i < 81; ++i) M.data()[i] = n(rng);
    return M;
  };
  const int K = 12;
  std::vector<WindowFactor> factors;
  factors.push_back(MakeSpeedBiasPrior(0, Zero(0), Vector9::Constant(0.5)));
  for (int k = 1; k < K; ++k) {
    Vector9 c;
    for (int i = 0; i < 9; ++i) c(i) = n(rng);
    WindowFactor f;
    f.cost = std::make_shared<LinearPair>(2.0 * Matrix9::Identity() + 0.2 * random9(),
                                          -Matrix9::Identity() + 0.2 * random9(), c);
    f.blocks = {{BlockKind::kSpeedBias, k - 1}, {BlockKind::kSpeedBias, k}};
    f.source = "linear";
    factors.push_back(f);
    if (k % 3 == 0) {  // over-determine: an absolute linear measurement now and then
      core::NavState m = Zero(k);
      m.v_world = Eigen::Vector3d(n(rng), n(rng), n(rng));
      factors.push_back(MakeSpeedBiasPrior(k, m, Vector9::Constant(2.0)));
    }
  }
  // Batch: everything at once.
  SlidingWindow batch(Exact());
  for (int k = 0; k < K; ++k) batch.AddKeyframe(k, Zero(k));
  for (const auto& f : factors) batch.AddFactor(f);
  batch.Solve(200);
  // Window of 4: keyframes enter one by one, the oldest is marginalized each time it is full.
  WindowOptions wo = Exact();
  wo.window_size = 4;
  SlidingWindow window(wo);
  std::size_t next = 0;
  for (int k = 0; k < K; ++k) {
    window.AddKeyframe(k, Zero(k));
    while (next < factors.size() && factors[next].blocks.back().id <= k)
      window.AddFactor(factors[next++]);
    window.Solve(200);
    while (static_cast<int>(window.size()) > wo.window_size) window.MarginalizeOldest();
  }
  ASSERT_EQ(window.size(), 4u);
  EXPECT_EQ(window.num_marginalized(), K - 4);
  // Marginalization of a linear problem loses nothing: the window's states equal the batch's
  // up to the iterative solver's convergence (LM, 200 iterations; values are O(1)).
  for (const auto& [id, s] : window.States()) {
    const core::NavState b = batch.State(id);
    EXPECT_LT((s.v_world - b.v_world).norm(), 1e-6) << id;
    EXPECT_LT((s.gyro_bias - b.gyro_bias).norm(), 1e-6) << id;
    EXPECT_LT((s.accel_bias - b.accel_bias).norm(), 1e-6) << id;
  }
}

TEST(SlidingWindow, AgreesWithTheBatchOnANonlinearPoseChain) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const int K = 60;
  std::vector<core::SE3> truth;
  for (int k = 0; k < K; ++k) {
    const double a = 0.08 * k;
    truth.emplace_back(Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())),
                       Eigen::Vector3d(10.0 * std::sin(a), 10.0 * (1.0 - std::cos(a)), 0.1 * k));
  }
  std::vector<WindowFactor> factors;
  core::Matrix6d strong = core::Matrix6d::Identity() * 1e6;
  factors.push_back(MakePosePrior(0, truth[0], strong));
  std::vector<core::SE3> guess = {truth[0]};
  for (int k = 1; k < K; ++k) {
    core::Vector6d xi;
    for (int i = 0; i < 6; ++i) xi(i) = (i < 3 ? 0.02 : 0.002) * n(rng);
    core::RelativePoseConstraint c;
    c.from_ns = k - 1;
    c.to_ns = k;
    c.T_from_to = truth[k - 1].Inverse() * truth[k] * core::ExpSE3(xi);
    c.information.diagonal() << 2500, 2500, 2500, 250000, 250000, 250000;
    factors.push_back(MakeRelativePoseFactor(c, k - 1, k));
    guess.push_back(guess.back() * c.T_from_to);
    if (k % 5 == 0) {  // an absolute position every 5 keyframes (loose)
      core::Matrix6d info = core::Matrix6d::Zero();
      info.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * 25.0;
      core::SE3 noisy = truth[k];
      noisy.translation += 0.2 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      factors.push_back(MakePosePrior(k, noisy, info));
    }
  }
  const auto state = [&](int k) {
    core::NavState s;
    s.stamp_ns = k;
    s.T_world_body = guess[static_cast<std::size_t>(k)];
    return s;
  };
  SlidingWindow batch(Exact());
  for (int k = 0; k < K; ++k) batch.AddKeyframe(k, state(k));
  for (const auto& f : factors) batch.AddFactor(f);
  batch.Solve(50);

  WindowOptions wo = Exact();
  wo.window_size = 10;
  SlidingWindow window(wo);
  std::size_t next = 0;
  double worst = 0.0;
  for (int k = 0; k < K; ++k) {
    window.AddKeyframe(k, state(k));
    while (next < factors.size() && factors[next].blocks.back().id <= k)
      window.AddFactor(factors[next++]);
    window.Solve(20);
    while (static_cast<int>(window.size()) > wo.window_size) window.MarginalizeOldest();
  }
  for (const auto& [id, s] : window.States())
    worst = std::max(
        worst, (s.T_world_body.translation - batch.State(id).T_world_body.translation).norm());
  std::printf("window N=10 vs batch, newest keyframes: worst position difference %.2e m\n", worst);
  EXPECT_LT(worst, 1e-3);
}

TEST(SlidingWindow, RejectsFactorsOnMissingBlocks) {
  SlidingWindow w(Exact());
  w.AddKeyframe(0, Zero(0));
  core::RelativePoseConstraint c;
  EXPECT_THROW(w.AddFactor(MakeRelativePoseFactor(c, 0, 1)), core::Error);
  EXPECT_THROW(w.AddKeyframe(0, Zero(1)), core::Error);
}

TEST(SlidingWindow, TheLoopLossKeepsAWrongClosureFromBendingTheTrajectory) {
  // A square loop of 40 keyframes (odometry with noise), two correct closures back to the start
  // and one wrong one (3 m off, as a closure to the wrong place along a repeating scene). With
  // backend.loop_loss cauchy the wrong closure is down-weighted; without it it bends the loop.
  const int K = 40;
  std::vector<core::SE3> truth;
  for (int k = 0; k < K; ++k) {
    const double a = 2.0 * M_PI * k / K;
    truth.emplace_back(
        Eigen::Quaterniond(Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ())),
        Eigen::Vector3d(10.0 * std::cos(a), 10.0 * std::sin(a), 0.0));
  }
  const auto solve = [&](const std::string& loss, bool wrong) {
    std::mt19937 rng(7);  // the same odometry noise in every solve
    std::normal_distribution<double> n(0.0, 1.0);
    WindowOptions wo = Exact();
    wo.loop_loss = loss;
    std::vector<WindowFactor> factors;
    factors.push_back(MakePosePrior(0, truth[0], core::Matrix6d::Identity() * 1e6));
    std::vector<core::SE3> guess = {truth[0]};
    for (int k = 1; k < K; ++k) {
      core::Vector6d xi;
      for (int i = 0; i < 6; ++i) xi(i) = (i < 3 ? 0.02 : 0.002) * n(rng);
      core::RelativePoseConstraint c;
      c.from_ns = k - 1;
      c.to_ns = k;
      c.T_from_to = truth[k - 1].Inverse() * truth[k] * core::ExpSE3(xi);
      c.information.diagonal() << 2500, 2500, 2500, 250000, 250000, 250000;
      factors.push_back(MakeRelativePoseFactor(c, k - 1, k));
      guess.push_back(guess.back() * c.T_from_to);
    }
    const auto closure = [&](int from, int to, const Eigen::Vector3d& error) {
      core::RelativePoseConstraint c;
      c.from_ns = from;
      c.to_ns = to;
      c.T_from_to =
          truth[static_cast<std::size_t>(from)].Inverse() * truth[static_cast<std::size_t>(to)];
      c.T_from_to.translation += error;
      c.information.diagonal() << 400, 400, 400, 40000, 40000, 40000;
      c.loop_closure = true;
      WindowFactor f = MakeRelativePoseFactor(c, from, to);
      f.loss = LoopLossOf(wo);
      factors.push_back(f);
    };
    closure(0, K - 1, Eigen::Vector3d::Zero());
    closure(1, K - 2, Eigen::Vector3d::Zero());
    if (wrong) closure(K / 4, 3 * K / 4, Eigen::Vector3d(3.0, 0.0, 0.0));
    SlidingWindow batch(wo);
    for (int k = 0; k < K; ++k) {
      core::NavState s;
      s.stamp_ns = k;
      s.T_world_body = guess[static_cast<std::size_t>(k)];
      batch.AddKeyframe(k, s);
    }
    for (const auto& f : factors) batch.AddFactor(f);
    batch.Solve(100);
    double worst = 0.0;
    for (int k = 0; k < K; ++k)
      worst = std::max(worst, (batch.State(k).T_world_body.translation -
                               truth[static_cast<std::size_t>(k)].translation)
                                  .norm());
    return worst;
  };
  WindowOptions none = Exact();
  none.loop_loss = "none";
  EXPECT_EQ(LoopLossOf(none), nullptr);
  EXPECT_NE(LoopLossOf(Exact()), nullptr) << "cauchy is the default";
  const double clean = solve("none", false);
  const double plain = solve("none", true);
  const double robust = solve("cauchy", true);
  std::printf(
      "worst position error: correct closures only %.3f m; with a wrong one, no loss %.3f m, "
      "cauchy %.3f m\n",
      clean, plain, robust);
  EXPECT_GT(plain, clean + 0.4);
  EXPECT_LT(robust, clean + 0.05);
}

}  // namespace
}  // namespace fieldslam::backends
