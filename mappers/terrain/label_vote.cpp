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
  for (int pass = 0; pass < options.passes; ++pass) {
    std::vector<std::uint8_t> next = ground;
    for (std::size_t i = 0; i < points.size(); ++i) {
      std::size_t n = 0, non_ground = 0;
      hash.ForEachWithin(points[i], radius, [&](std::uint32_t j) {
        ++n;
        non_ground += ground[j] ? 0 : 1;
      });
      const double fraction = static_cast<double>(non_ground) / static_cast<double>(n);
      if (ground[i] && fraction >= options.to_non_ground) {
        next[i] = 0;
        ++out.to_non_ground;
      } else if (!ground[i] && fraction <= options.to_ground) {
        next[i] = 1;
        ++out.to_ground;
      }
    }
    ground.swap(next);
  }
  return out;
}

}  // namespace fieldslam::mappers::terrain
