#include "mappers/terrain/label_vote.hpp"

#include <cmath>
#include <unordered_map>

namespace fieldslam::mappers::terrain {
namespace {

/// Points hashed into cubes of the vote radius: a radius query visits 27 cubes.
class CubeHash {
 public:
  CubeHash(const std::vector<Eigen::Vector3f>& points, double cube_m)
      : inv_(1.0 / cube_m), points_(points) {
    for (std::uint32_t i = 0; i < points.size(); ++i) cubes_[Key(Cell(points[i]))].push_back(i);
  }
  template <class F>
  void ForEachWithin(const Eigen::Vector3f& p, float radius, F&& f) const {
    const Eigen::Vector3i c = Cell(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cubes_.find(Key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cubes_.end()) continue;
          for (const std::uint32_t j : it->second)
            if ((points_[j] - p).squaredNorm() <= radius * radius) f(j);
        }
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3f& p) const {
    return {static_cast<int>(std::floor(p.x() * inv_)), static_cast<int>(std::floor(p.y() * inv_)),
            static_cast<int>(std::floor(p.z() * inv_))};
  }
  static std::uint64_t Key(const Eigen::Vector3i& c) {
    const auto axis = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1fffff; };
    return (axis(c.x()) << 42) | (axis(c.y()) << 21) | axis(c.z());
  }

  double inv_;
  const std::vector<Eigen::Vector3f>& points_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cubes_;
};

}  // namespace

VoteResult VoteClasses(const std::vector<Eigen::Vector3f>& points,
                       std::vector<std::uint8_t>& ground, const VoteOptions& options) {
  VoteResult out;
  if (!(options.radius_m > 0.0) || points.empty()) return out;
  const CubeHash hash(points, options.radius_m);
  const float radius = static_cast<float>(options.radius_m);
  // Neighbours (itself included) and non-ground neighbours per point, counted once; a pass
  // then updates the counts around the points it flipped only (the radius is symmetric), which
  // gives the same classes as recounting every point on every pass.
  std::vector<std::uint32_t> n(points.size(), 0), non_ground(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i)
    hash.ForEachWithin(points[i], radius, [&](std::uint32_t j) {
      ++n[i];
      non_ground[i] += ground[j] ? 0 : 1;
    });
  std::vector<std::uint32_t> flipped;
  for (int pass = 0; pass < options.passes; ++pass) {
    flipped.clear();
    for (std::uint32_t i = 0; i < points.size(); ++i) {
      const double fraction = static_cast<double>(non_ground[i]) / static_cast<double>(n[i]);
      if (ground[i] ? fraction >= options.to_non_ground : fraction <= options.to_ground)
        flipped.push_back(i);
    }
    if (flipped.empty()) break;
    for (const std::uint32_t i : flipped) {
      ground[i] = ground[i] ? 0 : 1;
      ++(ground[i] ? out.to_ground : out.to_non_ground);
      hash.ForEachWithin(points[i], radius, [&](std::uint32_t j) {
        non_ground[j] = ground[i] ? non_ground[j] - 1 : non_ground[j] + 1;
      });
    }
  }
  return out;
}

}  // namespace fieldslam::mappers::terrain
