// Variance component estimation (backends/variance_components.hpp) on a simulated SE(3) chain
// with known noise: odometry relative poses of sigma a and absolute position fixes of sigma b,
// configured 3x wrong (in both directions); the estimate recovers a and b, and the fused
// trajectory is as good as with the true sigmas.
#include "backends/variance_components.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "backends/factor_builder.hpp"
#include "backends/global_graph.hpp"

namespace fieldslam {
namespace {

using backends::WindowFactor;

constexpr int kKeyframes = 400;      // 1 m steps along a winding path
constexpr int kFixEvery = 2;         // a position fix every 2nd keyframe
constexpr double kOdoM = 0.1;        // odometry translation noise per step, m (true a)
constexpr double kOdoRad = 0.01;     // its rotation noise per step, rad
constexpr double kFixM = 0.3;        // fix noise per axis, m (true b)
constexpr int kMaxSolves = 10;       // VCE re-solves at most
constexpr double kTolerance = 0.05;  // as backend.variance_components_tolerance

struct Chain {
  std::vector<core::SE3> truth;
  std::vector<core::SE3> odometry;  // T_k_k+1 measured
  std::vector<Eigen::Vector3d> fixes;
};

Chain Simulate(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Chain c;
  core::SE3 T;
  for (int k = 0; k < kKeyframes; ++k) {
    c.truth.push_back(T);
    const double yaw = 0.08 * std::sin(0.05 * k) + 0.02;
    const core::SE3 step(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                         Eigen::Vector3d(1.0, 0.0, 0.02 * std::cos(0.1 * k)));
    T = T * step;
  }
  for (int k = 0; k + 1 < kKeyframes; ++k) {
    core::SE3 rel = c.truth[k].Inverse() * c.truth[k + 1];
    const Eigen::Vector3d dphi(n(rng), n(rng), n(rng));
    rel.translation += kOdoM * Eigen::Vector3d(n(rng), n(rng), n(rng));
    rel.rotation = rel.rotation *
                   Eigen::Quaterniond(Eigen::AngleAxisd(kOdoRad * dphi.norm(), dphi.normalized()));
    c.odometry.push_back(rel);
  }
  for (int k = 0; k < kKeyframes; k += kFixEvery)
    c.fixes.push_back(c.truth[k].translation + kFixM * Eigen::Vector3d(n(rng), n(rng), n(rng)));
  return c;
}

// The batch over the chain with the configured sigmas (true sigmas times the scales), started
// from the dead-reckoned odometry, with the variance factors applied.
backends::GlobalSolveJob Job(const Chain& c, double odo_scale, double fix_scale,
                             const backends::VarianceComponents& vc) {
  backends::GlobalSolveJob job;
  core::SE3 T;
  for (int k = 0; k < kKeyframes; ++k) {
    core::NavState s;
    s.T_world_body = T;
    job.state.InsertKeyframe(k, s);
    job.keyframes.push_back(k);
    if (k + 1 < kKeyframes) T = T * c.odometry[k];
  }
  core::Matrix6d gauge = core::Matrix6d::Identity() * 1e8;
  job.factors.push_back(backends::MakePosePrior(0, c.truth[0], gauge));
  core::Matrix6d odo = core::Matrix6d::Zero();
  odo.diagonal() << Eigen::Vector3d::Constant(1.0 / std::pow(kOdoM * odo_scale, 2)),
      Eigen::Vector3d::Constant(1.0 / std::pow(kOdoRad * odo_scale, 2));
  for (int k = 0; k + 1 < kKeyframes; ++k) {
    core::RelativePoseConstraint r;
    r.T_from_to = c.odometry[k];
    r.information = odo;
    r.source = "odometry";
    job.factors.push_back(backends::MakeRelativePoseFactor(r, k, k + 1));
  }
  core::Matrix6d fix = core::Matrix6d::Zero();  // position only
  fix.diagonal().head<3>().setConstant(1.0 / std::pow(kFixM * fix_scale, 2));
  for (std::size_t i = 0; i < c.fixes.size(); ++i) {
    WindowFactor f =
        backends::MakePosePrior(static_cast<std::int64_t>(i) * kFixEvery,
                                core::SE3(Eigen::Quaterniond::Identity(), c.fixes[i]), fix);
    f.source = "gnss";
    job.factors.push_back(std::move(f));
  }
  vc.Apply(job.factors);
  return job;
}

struct Fused {
  double rmse_m = 0.0;     // positions against the truth
  double odo_sigma = 0.0;  // estimated sigma / true sigma
  double fix_sigma = 0.0;
  int solves = 0;
};

double Rmse(const Chain& c, const backends::GraphState& s) {
  double sum = 0.0;
  for (int k = 0; k < kKeyframes; ++k)
    sum += (s.Keyframe(k).state.T_world_body.translation - c.truth[k].translation).squaredNorm();
  return std::sqrt(sum / kKeyframes);
}

// As the estimator's backend.variance_components loop (estimator_global.cpp).
Fused Run(const Chain& c, double odo_scale, double fix_scale, bool vce) {
  backends::WindowOptions options;
  backends::VarianceComponents vc;
  Fused out;
  for (;; ++out.solves) {
    backends::GlobalSolveJob job = Job(c, odo_scale, fix_scale, vc);
    const std::vector<WindowFactor> factors = job.factors;
    backends::GlobalSolveResult r = backends::GlobalGraph::Solve(std::move(job), options);
    EXPECT_TRUE(r.report.usable) << r.report.message;
    out.rmse_m = Rmse(c, r.state);
    if (!vce) return out;
    const auto groups = backends::EstimateVarianceGroups(r.state, factors);
    if (backends::LargestVarianceChange(groups) < kTolerance || out.solves >= kMaxSolves) break;
    vc.Update(groups);
  }
  out.odo_sigma = odo_scale * std::sqrt(vc.factors().at("odometry"));
  out.fix_sigma = fix_scale * std::sqrt(vc.factors().at("gnss"));
  return out;
}

void ExpectRecovered(unsigned seed, double odo_scale, double fix_scale) {
  const Chain c = Simulate(seed);
  const Fused truth = Run(c, 1.0, 1.0, false);
  const Fused wrong = Run(c, odo_scale, fix_scale, false);
  const Fused vce = Run(c, odo_scale, fix_scale, true);
  std::printf(
      "seed %u, configured odometry x%.2f, fixes x%.2f: estimated sigmas x%.3f, x%.3f of the "
      "truth after %d re-solves; position RMSE %.4f m (true sigmas %.4f, configured %.4f)\n",
      seed, odo_scale, fix_scale, vce.odo_sigma, vce.fix_sigma, vce.solves, vce.rmse_m,
      truth.rmse_m, wrong.rmse_m);
  EXPECT_NEAR(vce.odo_sigma, 1.0, 0.15) << "seed " << seed;
  EXPECT_NEAR(vce.fix_sigma, 1.0, 0.15) << "seed " << seed;
  EXPECT_LT(vce.solves, kMaxSolves) << "seed " << seed << ": not converged";
  EXPECT_LE(vce.rmse_m, 1.03 * truth.rmse_m) << "seed " << seed;
}

// Seeds 1-3 were looked at while writing this; seed 4 was first run once the bounds were set.
TEST(VarianceComponents, RecoversOdometryAndFixSigmasConfigured3xWrong) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    ExpectRecovered(seed, 3.0, 1.0 / 3.0);  // odometry trusted too little, fixes too much
    ExpectRecovered(seed, 1.0 / 3.0, 3.0);  // the other way round
  }
}

TEST(VarianceComponents, GroupsAreSourcesWithLoopsApartAndPriorsLeftOut) {
  WindowFactor f;
  f.source = "lidar";
  EXPECT_EQ(backends::VarianceGroupOf(f), "lidar");
  f.loop_closure = true;
  EXPECT_EQ(backends::VarianceGroupOf(f), "lidar loop");
  f.source = "prior";
  EXPECT_EQ(backends::VarianceGroupOf(f), "");
}

}  // namespace
}  // namespace fieldslam
