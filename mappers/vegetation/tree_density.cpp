#include "mappers/vegetation/tree_density.hpp"

#include <algorithm>
#include <cmath>

namespace fieldslam::mappers::vegetation {
namespace {

double Scott(const std::vector<Eigen::Vector2d>& trees, int axis) {
  if (trees.size() < 2) return 0.0;
  double mean = 0.0, m2 = 0.0;
  for (const auto& t : trees) mean += t[axis];
  mean /= static_cast<double>(trees.size());
  for (const auto& t : trees) m2 += (t[axis] - mean) * (t[axis] - mean);
  const double sigma = std::sqrt(m2 / static_cast<double>(trees.size() - 1));
  return sigma * std::pow(static_cast<double>(trees.size()), -1.0 / 6.0);
}

}  // namespace

TreeDensity KernelDensity(const std::vector<Eigen::Vector2d>& trees, const io::GridRaster& like,
                          const DensityOptions& options) {
  TreeDensity out;
  out.raster = like;
  out.raster.values.assign(static_cast<std::size_t>(like.cols) * like.rows, 0.0f);
  if (options.bandwidth_m > 0.0) {
    out.bandwidth_x_m = out.bandwidth_y_m = options.bandwidth_m;
  } else {
    out.bandwidth_x_m = std::max(Scott(trees, 0), options.min_bandwidth_m);
    out.bandwidth_y_m = std::max(Scott(trees, 1), options.min_bandwidth_m);
  }
  const double hx = std::max(out.bandwidth_x_m, 1e-6), hy = std::max(out.bandwidth_y_m, 1e-6);
  const double norm = 1e4 / (2.0 * M_PI * hx * hy);
  const double cell = like.cell_m;
  for (const Eigen::Vector2d& t : trees) {
    // Kernels are cut at 4 sigma (the dropped mass is 6e-5 per axis).
    const int c0 = std::max(0, static_cast<int>(std::floor((t.x() - 4 * hx - like.min_x) / cell)));
    const int c1 =
        std::min(like.cols - 1, static_cast<int>(std::floor((t.x() + 4 * hx - like.min_x) / cell)));
    const int r0 = std::max(0, static_cast<int>(std::floor((like.max_y - t.y() - 4 * hy) / cell)));
    const int r1 =
        std::min(like.rows - 1, static_cast<int>(std::floor((like.max_y - t.y() + 4 * hy) / cell)));
    for (int r = r0; r <= r1; ++r) {
      const double dy = (like.max_y - (r + 0.5) * cell - t.y()) / hy;
      for (int c = c0; c <= c1; ++c) {
        const double dx = (like.min_x + (c + 0.5) * cell - t.x()) / hx;
        out.raster.values[static_cast<std::size_t>(r) * like.cols + c] +=
            static_cast<float>(norm * std::exp(-0.5 * (dx * dx + dy * dy)));
      }
    }
  }
  return out;
}

}  // namespace fieldslam::mappers::vegetation
