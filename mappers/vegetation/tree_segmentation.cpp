#include "mappers/vegetation/tree_segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

#include "mappers/vegetation/tree_voxels.hpp"

namespace fieldslam::mappers::vegetation {

std::vector<std::int32_t> GrowTrees(const std::vector<Eigen::Vector3f>& points,
                                    const std::vector<Stem>& stems,
                                    const SegmentationOptions& options) {
  std::vector<std::int32_t> instance(points.size(), 0);
  if (points.empty() || stems.empty()) return instance;
  const VoxelIndex index(points, {}, options.voxel_m);
  const auto cells = static_cast<std::size_t>(index.Cells());
  std::vector<float> dist(cells, std::numeric_limits<float>::infinity());
  std::vector<std::int32_t> label(cells, -1);
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (std::size_t k = 0; k < stems.size(); ++k)
    for (const std::uint32_t i : stems[k].points) {
      const int c = index.Find(points[i]);
      if (c < 0 || label[c] >= 0) continue;
      label[c] = static_cast<std::int32_t>(k);
      dist[c] = 0.0f;
      queue.emplace(0.0f, c);
    }
  const double r2 = options.max_radius_m * options.max_radius_m;
  while (!queue.empty()) {
    const auto [d, c] = queue.top();
    queue.pop();
    if (d > dist[c]) continue;
    const Eigen::Vector2d& stem = stems[static_cast<std::size_t>(label[c])].position;
    for (const int nb : index.Neighbours(c, options.neighbour_voxels)) {
      const double r_nb = (index.Centroid(nb).head<2>().cast<double>() - stem).squaredNorm();
      if (r_nb > r2) continue;
      const double r_c = (index.Centroid(c).head<2>().cast<double>() - stem).norm();
      const double outward = std::max(0.0, std::sqrt(r_nb) - r_c);
      const float nd = d + (index.Centroid(nb) - index.Centroid(c)).norm() +
                       static_cast<float>(options.radial_penalty * outward);
      if (nd >= dist[nb]) continue;
      dist[nb] = nd;
      label[nb] = label[c];
      queue.emplace(nd, nb);
    }
  }
  for (int c = 0; c < index.Cells(); ++c) {
    if (label[c] < 0) continue;
    for (const std::uint32_t i : index.Points(c)) instance[i] = label[c] + 1;
  }
  return instance;
}

}  // namespace fieldslam::mappers::vegetation
