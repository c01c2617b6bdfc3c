// The neighbourhood class vote (mappers/terrain/label_vote.hpp): off at radius 0; the flank of
// a small plant inside the cloth's band turns non-ground; an isolated high noise point on a
// plane turns ground; bare ground stays ground but for a rim next to the plant; the counts kept
// across passes give the classes of recounting every point on every pass.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "mappers/terrain/label_vote.hpp"

namespace fieldslam::mappers::terrain {
namespace {

/// A 1 m plane every 2 cm (ground) with a 0.2 m tall ring of points at (0.5, 0.5): its lowest
/// 4 levels classed ground (within a 0.1 m band), the rest non-ground; `flank` holds the upper
/// two of those levels (6 and 8 cm up).
struct Scene {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint8_t> ground;
  std::vector<std::size_t> flank;  ///< The column's points classed ground.
};

Scene PlaneWithPlant() {
  Scene s;
  for (int i = 0; i <= 50; ++i)
    for (int j = 0; j <= 50; ++j) {
      const float x = 0.02f * static_cast<float>(i), y = 0.02f * static_cast<float>(j);
      if (std::abs(x - 0.5f) < 0.05f && std::abs(y - 0.5f) < 0.05f) continue;  // under the plant
      s.points.emplace_back(x, y, 0.0f);
      s.ground.push_back(1);
    }
  for (int k = 1; k <= 10; ++k)
    for (int a = 0; a < 8; ++a) {
      const float phi = 0.785f * static_cast<float>(a);
      s.points.emplace_back(0.5f + 0.04f * std::cos(phi), 0.5f + 0.04f * std::sin(phi),
                            0.02f * static_cast<float>(k));
      const bool in_band = k <= 4;
      s.ground.push_back(in_band ? 1 : 0);
      if (in_band && k >= 3) s.flank.push_back(s.points.size() - 1);
    }
  return s;
}

TEST(TerrainLabelVote, OffAtRadiusZero) {
  Scene s = PlaneWithPlant();
  const std::vector<std::uint8_t> before = s.ground;
  const VoteResult r = VoteClasses(s.points, s.ground, VoteOptions{});
  EXPECT_EQ(s.ground, before);
  EXPECT_EQ(r.to_ground + r.to_non_ground, 0u);
}

TEST(TerrainLabelVote, PlantFlankTurnsNonGroundAndSoilStaysGround) {
  Scene s = PlaneWithPlant();
  // An isolated noise point 6 cm above the plane, far from the plant, classed non-ground.
  s.points.emplace_back(0.2f, 0.2f, 0.06f);
  s.ground.push_back(0);
  VoteOptions o;
  o.radius_m = 0.08;
  const VoteResult r = VoteClasses(s.points, s.ground, o);
  for (const std::size_t i : s.flank) EXPECT_EQ(s.ground[i], 0) << s.points[i].transpose();
  EXPECT_EQ(s.ground.back(), 1);
  EXPECT_GE(r.to_non_ground, s.flank.size());
  std::size_t plane_lost = 0, plane = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    if (s.points[i].z() != 0.0f) continue;
    ++plane;
    const double d = std::hypot(s.points[i].x() - 0.5, s.points[i].y() - 0.5);
    if (!s.ground[i]) {
      ++plane_lost;
      EXPECT_LT(d, 0.04 + 0.08 + 1e-6);  // only next to the plant
    }
  }
  EXPECT_LT(plane_lost, plane / 50);
}

TEST(TerrainLabelVote, PassesMatchARecountOfEveryPoint) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 0.5f);
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint8_t> ground;
  for (int i = 0; i < 1500; ++i) {
    points.emplace_back(u(rng), u(rng), 0.2f * u(rng));
    ground.push_back(u(rng) < 0.35f ? 1 : 0);
  }
  VoteOptions o;
  o.radius_m = 0.05;
  o.to_non_ground = 0.3;
  o.to_ground = 0.2;
  o.passes = 4;
  std::vector<std::uint8_t> expected = ground;
  for (int pass = 0; pass < o.passes; ++pass) {
    std::vector<std::uint8_t> next = expected;
    for (std::size_t i = 0; i < points.size(); ++i) {
      std::size_t n = 0, non_ground = 0;
      for (std::size_t j = 0; j < points.size(); ++j) {
        if ((points[j] - points[i]).squaredNorm() > 0.05f * 0.05f) continue;
        ++n;
        non_ground += expected[j] ? 0 : 1;
      }
      const double f = static_cast<double>(non_ground) / static_cast<double>(n);
      if (expected[i] && f >= o.to_non_ground) next[i] = 0;
      if (!expected[i] && f <= o.to_ground) next[i] = 1;
    }
    expected.swap(next);
  }
  const VoteResult r = VoteClasses(points, ground, o);
  EXPECT_EQ(ground, expected);
  EXPECT_GT(r.to_ground + r.to_non_ground, 50u);
}

}  // namespace
}  // namespace fieldslam::mappers::terrain
