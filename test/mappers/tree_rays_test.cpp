// mappers/vegetation/tree_rays.hpp: a stem scanned from one point with range noise along the
// rays (a LiDAR's): the circle fit comes out small, the along-ray refit recovers the diameter.
#include "mappers/vegetation/tree_rays.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace fieldslam::mappers::vegetation {
namespace {

/// Returns of rays from `sensor` every 0.2 deg hitting the circle (c, r), 4 per ray (rings),
/// range noise `sigma` along the ray.
void Scan(const Eigen::Vector2d& sensor, const Eigen::Vector2d& c, double r, double sigma,
          std::mt19937_64& rng, std::vector<Eigen::Vector2d>& pts,
          std::vector<Eigen::Vector2d>& origins) {
  std::normal_distribution<double> noise(0.0, sigma);
  for (int j = 0; j < 1800; ++j) {
    const double az = 2.0 * M_PI * j / 1800.0;
    const Eigen::Vector2d u(std::cos(az), std::sin(az)), sc = sensor - c;
    const double b = u.dot(sc), disc = b * b - (sc.squaredNorm() - r * r);
    if (disc < 0.0 || -b - std::sqrt(disc) <= 0.0) continue;
    for (int ring = 0; ring < 4; ++ring) {
      pts.push_back(sensor + (-b - std::sqrt(disc) + noise(rng)) * u);
      origins.push_back(sensor);
    }
  }
}

TEST(TreeRays, AlongRayRefitRemovesTheCircleFitsBias) {
  double circle_bias = 0.0, ray_bias = 0.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    std::mt19937_64 rng(seed);
    std::vector<Eigen::Vector2d> pts, origins;
    // A 0.19 m stem 3.6 m away, seen from two points of a pass, 3 cm noise (the simulator's).
    Scan({-3.6, 0.0}, {0.0, 0.0}, 0.095, 0.03, rng, pts, origins);
    Scan({-2.5, -2.6}, {0.0, 0.0}, 0.095, 0.03, rng, pts, origins);
    const CircleFit circle = FitCircle(pts, CircleFitOptions{0.04, 200, 0.75, seed});
    ASSERT_TRUE(circle.converged) << seed;
    const CircleFit ray = RefineCircleAlongRays(pts, origins, circle, 0.1);
    circle_bias += 2.0 * circle.radius_m - 0.19;
    ray_bias += 2.0 * ray.radius_m - 0.19;
    EXPECT_NEAR(2.0 * ray.radius_m, 0.19, 0.02) << seed;
    EXPECT_LT(ray.center.norm(), 0.02) << seed;
  }
  EXPECT_LT(circle_bias / 5.0, -0.01);  // the bias the refit is for
  EXPECT_LT(std::abs(ray_bias / 5.0), 0.005);
}

// The refit's standard error (what dbh.max_dbh_sigma_m gates on) is honest and grows where the
// returns leave the diameter open: a 0.39 m stem 18.7 m away seen from one side of a pass (a few
// rays per ring, 3 cm noise) against the 0.19 m stem 3.6 m away of the test above.
TEST(TreeRays, StandardErrorGrowsForAStemSeenFromFarOnOneSide) {
  double near_sigma = 0.0, far_sigma = 0.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    std::mt19937_64 rng(seed);
    std::vector<Eigen::Vector2d> near_p, near_o, far_p, far_o;
    Scan({-3.6, 0.0}, {0.0, 0.0}, 0.095, 0.03, rng, near_p, near_o);
    Scan({-2.5, -2.6}, {0.0, 0.0}, 0.095, 0.03, rng, near_p, near_o);
    for (const double x : {-18.7, -18.6, -18.5})
      Scan({x, -0.3}, {0.0, 0.0}, 0.195, 0.03, rng, far_p, far_o);
    const CircleFit near_c = FitCircle(near_p, CircleFitOptions{0.04, 200, 0.75, seed});
    const CircleFit far_c = FitCircle(far_p, CircleFitOptions{0.04, 200, 0.75, seed});
    ASSERT_TRUE(near_c.converged && far_c.converged) << seed;
    const CircleFit near = RefineCircleAlongRays(near_p, near_o, near_c, 0.1);
    const CircleFit far = RefineCircleAlongRays(far_p, far_o, far_c, 0.1);
    ASSERT_TRUE(std::isfinite(near.radius_sigma_m) && std::isfinite(far.radius_sigma_m)) << seed;
    EXPECT_LE(2.0 * near.radius_sigma_m, 0.02) << seed;  // kept by the default gate
    EXPECT_LE(std::abs(far.radius_m - 0.195), 3.0 * far.radius_sigma_m) << seed;
    near_sigma += near.radius_sigma_m;
    far_sigma += far.radius_sigma_m;
  }
  EXPECT_GT(far_sigma, 2.0 * near_sigma);
}

// Pose drift between keyframes, as an estimated run's (the seed-5 forest flight's keyframes
// drift by 1-4 cm, sideways to the view, over a pass): a 0.4 m stem seen from 20 keyframes
// approaching it from 8 to 6 m within 5 deg of bearing, each keyframe's returns and origin moved
// together by a sideways drift growing from -2 to +2 cm (plus 5 mm jitter), 3 cm range noise.
// The rigid refit scatters (DBH -1.8..+2.1 cm over the seeds, RMS 1.3 cm: the drift widens the
// silhouette and the returns do not fit one circle); with per-keyframe offsets
// (keyframe_sigma_m = 2 cm) the DBH stays within 1 cm (RMS 0.45 cm). Without keyframes it is the
// rigid refit.
TEST(TreeRays, PerKeyframeOffsetsUndoThePoseDrift) {
  double rigid2 = 0.0, offset2 = 0.0, offset_max = 0.0;
  constexpr int kSeeds = 8;
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> jitter(0.0, 0.005);
    std::vector<Eigen::Vector2d> pts, origins;
    std::vector<std::int64_t> keyframes;
    for (int k = 0; k < 20; ++k) {
      const double f = k / 19.0, bearing = M_PI + (-2.5 + 5.0 * f) * M_PI / 180.0;
      const Eigen::Vector2d view(std::cos(bearing), std::sin(bearing));
      const Eigen::Vector2d side(-view.y(), view.x());
      const Eigen::Vector2d o =
          (-0.02 + 0.04 * f) * side + Eigen::Vector2d(jitter(rng), jitter(rng));
      const std::size_t first = pts.size();
      Scan((8.0 - 2.0 * f) * view, {0.0, 0.0}, 0.2, 0.03, rng, pts, origins);
      for (std::size_t i = first; i < pts.size(); ++i) {
        pts[i] += o;
        origins[i] += o;
        keyframes.push_back(100 + 3 * k);  // any ids
      }
    }
    const CircleFit circle = FitCircle(pts, CircleFitOptions{0.04, 200, 0.75, seed});
    ASSERT_TRUE(circle.converged) << seed;
    const CircleFit rigid = RefineCircleAlongRays(pts, origins, circle, 0.1);
    const CircleFit same = RefineCircleAlongRays(pts, origins, circle, 0.1, {}, 0.02);
    EXPECT_EQ(same.radius_m, rigid.radius_m) << seed;  // no keyframes: no offsets
    const CircleFit offsets = RefineCircleAlongRays(pts, origins, circle, 0.1, keyframes, 0.02);
    ASSERT_TRUE(std::isfinite(offsets.radius_sigma_m)) << seed;
    EXPECT_LT(offsets.center.norm(), 0.01) << seed;
    rigid2 += std::pow(2.0 * rigid.radius_m - 0.4, 2) / kSeeds;
    offset2 += std::pow(2.0 * offsets.radius_m - 0.4, 2) / kSeeds;
    offset_max = std::max(offset_max, std::abs(2.0 * offsets.radius_m - 0.4));
  }
  EXPECT_LT(std::sqrt(offset2), 0.006);
  EXPECT_LT(offset_max, 0.01);
  EXPECT_GT(std::sqrt(rigid2), 2.0 * std::sqrt(offset2));
}

TEST(TreeRays, TooFewOrMismatchedReturnsKeepTheStart) {
  CircleFit start;
  start.center = Eigen::Vector2d(1, 2);
  start.radius_m = 0.1;
  start.converged = true;
  const CircleFit a = RefineCircleAlongRays({{1, 2}}, {{0, 0}}, start, 0.1);
  EXPECT_EQ(a.radius_m, 0.1);
  const CircleFit b = RefineCircleAlongRays({{1, 2}, {1, 3}, {2, 2}}, {{0, 0}}, start, 0.1);
  EXPECT_EQ(b.center, start.center);
}

}  // namespace
}  // namespace fieldslam::mappers::vegetation
