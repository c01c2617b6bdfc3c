// mappers/vegetation/tree_circle_fit.hpp: the stem circle fit on full circles and on the half
// arc a stem shows one sensor, with range noise and outliers (branches), over several seeds.
#include "mappers/vegetation/tree_circle_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace fieldslam::mappers::vegetation {
namespace {

/// Points on an arc of `arc_deg` of the circle (c, r) with radial noise `sigma`, plus
/// `outliers` points of branch stubs (4 random directions, 5-50 cm out from the bark).
std::vector<Eigen::Vector2d> Arc(const Eigen::Vector2d& c, double r, double arc_deg, int n,
                                 double sigma, int outliers, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i) {
    const double a = (arc_deg * M_PI / 180.0) * (i + 0.5) / n;
    pts.push_back(c + (r + noise(rng)) * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  double branch[4];
  for (double& b : branch) b = (arc_deg * M_PI / 180.0) * u(rng);
  for (int i = 0; i < outliers; ++i) {
    const double a = branch[i % 4] + noise(rng) / r, d = r + 0.05 + 0.45 * u(rng);
    pts.push_back(c + d * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return pts;
}

TEST(TreeCircleFit, ExactCircleIsRecovered) {
  const auto pts = Arc({3.0, -2.0}, 0.2, 360, 40, 0.0, 0, 1);
  const CircleFit a = FitCircleAlgebraic(pts);
  ASSERT_TRUE(a.converged);
  EXPECT_NEAR(a.radius_m, 0.2, 1e-9);
  const CircleFit f = FitCircle(pts, CircleFitOptions{});
  ASSERT_TRUE(f.converged);
  EXPECT_NEAR(f.radius_m, 0.2, 1e-9);
  EXPECT_NEAR((f.center - Eigen::Vector2d(3.0, -2.0)).norm(), 0.0, 1e-9);
  EXPECT_EQ(f.inliers, 40u);
  EXPECT_GT(f.arc_deg, 350.0);
}

TEST(TreeCircleFit, HalfArcWithNoiseAndBranchesOverSeeds) {
  // A 30 cm stem seen from one side (150 deg), 1 cm noise, 20 % outliers on branch stubs: the
  // diameter within 1.5 cm on every seed; the algebraic fit alone is biased low on such arcs.
  double algebraic_bias = 0.0, geometric_bias = 0.0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const auto clean = Arc({0.0, 0.0}, 0.15, 150, 80, 0.01, 0, seed);
    const auto pts = Arc({0.0, 0.0}, 0.15, 150, 80, 0.01, 16, seed);
    const CircleFit f = FitCircle(pts, CircleFitOptions{0.03, 300, 0.75, seed});
    ASSERT_TRUE(f.converged) << seed;
    EXPECT_NEAR(2.0 * f.radius_m, 0.30, 0.015) << seed;
    EXPECT_LT(f.center.norm(), 0.015) << seed;
    EXPECT_GT(f.arc_deg, 120.0) << seed;
    EXPECT_LT(f.rmse_m, 0.02) << seed;
    algebraic_bias += FitCircleAlgebraic(clean).radius_m - 0.15;
    geometric_bias += RefineCircleGeometric(clean, FitCircleAlgebraic(clean)).radius_m - 0.15;
  }
  EXPECT_LT(std::abs(geometric_bias), std::abs(algebraic_bias));
}

// The radius' standard error (dbh.max_dbh_sigma_m gates the DBH on it) covers the error of a
// 200 deg arc and grows on a 70 deg one (0.45 m stem, 150 points, 2 cm noise); on the short arc
// the linearised error underestimates the real one (the fit is non-linear there), but it is
// still over the gate.
TEST(TreeCircleFit, RadiusStandardErrorGrowsOnAShortArc) {
  double short_sigma = 0.0, long_sigma = 0.0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const CircleFit s = FitCircle(Arc({0, 0}, 0.225, 70, 150, 0.02, 0, seed), CircleFitOptions{});
    const CircleFit l = FitCircle(Arc({0, 0}, 0.225, 200, 150, 0.02, 0, seed), CircleFitOptions{});
    ASSERT_TRUE(s.converged && l.converged) << seed;
    EXPECT_LE(std::abs(l.radius_m - 0.225), 3.5 * l.radius_sigma_m) << seed;
    short_sigma += s.radius_sigma_m;
    long_sigma += l.radius_sigma_m;
  }
  EXPECT_GT(short_sigma, 3.0 * long_sigma);
  EXPECT_LT(2.0 * long_sigma / 10.0, 0.02);   // a DBH is kept
  EXPECT_GT(2.0 * short_sigma / 10.0, 0.02);  // no DBH
}

TEST(TreeCircleFit, DegenerateInputsDoNotConverge) {
  EXPECT_FALSE(FitCircle({}, CircleFitOptions{}).converged);
  EXPECT_FALSE(FitCircle({{0, 0}, {1, 1}}, CircleFitOptions{}).converged);
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i < 20; ++i) line.emplace_back(0.01 * i, 0.02 * i);
  EXPECT_FALSE(FitCircleAlgebraic(line).converged);
  EXPECT_FALSE(FitCircle(line, CircleFitOptions{}).converged);
}

}  // namespace
}  // namespace fieldslam::mappers::vegetation
