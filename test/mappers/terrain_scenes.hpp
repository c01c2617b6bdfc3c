#pragma once
// Synthetic point clouds for the terrain tests: planes, ramps, boxes, sampled on a regular
// x-y lattice (airborne-like: one return per lattice node from above) with seeded noise.

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

namespace fieldslam::test::terrain {

/// z = f(x, y) sampled every `step` m over [0, size]^2, plus N(0, noise) in z.
template <class F>
std::vector<Eigen::Vector3f> Surface(double size, double step, double noise, unsigned seed, F f) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  std::vector<Eigen::Vector3f> out;
  const int k = static_cast<int>(std::round(size / step));
  for (int i = 0; i <= k; ++i)
    for (int j = 0; j <= k; ++j) {
      const double x = i * step, y = j * step;
      out.emplace_back(static_cast<float>(x), static_cast<float>(y),
                       static_cast<float>(f(x, y) + (noise > 0 ? n(rng) : 0.0)));
    }
  return out;
}

/// A flat plane at z = 0 with a box [x0, x0 + w] x [y0, y0 + w] x [0, h] standing on it, seen
/// from above: lattice nodes inside the footprint return the top, plus the four side walls
/// sampled every `step`; `is_box` flags the box points.
inline std::vector<Eigen::Vector3f> BoxOnPlane(double size, double step, double x0, double y0,
                                               double w, double h, std::vector<bool>* is_box) {
  std::vector<Eigen::Vector3f> out;
  is_box->clear();
  const auto add = [&](double x, double y, double z, bool box) {
    out.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    is_box->push_back(box);
  };
  const int k = static_cast<int>(std::round(size / step));
  for (int i = 0; i <= k; ++i)
    for (int j = 0; j <= k; ++j) {
      const double x = i * step, y = j * step;
      const bool inside = x >= x0 && x <= x0 + w && y >= y0 && y <= y0 + w;
      add(x, y, inside ? h : 0.0, inside);
    }
  for (double z = step; z < h; z += step)
    for (double t = 0; t <= w + 1e-9; t += step) {
      add(x0 + t, y0, z, true);
      add(x0 + t, y0 + w, z, true);
      add(x0, y0 + t, z, true);
      add(x0 + w, y0 + t, z, true);
    }
  return out;
}

}  // namespace fieldslam::test::terrain
