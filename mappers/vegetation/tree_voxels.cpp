#include "mappers/vegetation/tree_voxels.hpp"

#include <algorithm>
#include <cmath>

namespace fieldslam::mappers::vegetation {

std::uint64_t VoxelIndex::Pack(const Eigen::Vector3i& k) {
  const auto u = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFF; };
  return u(k.x()) | (u(k.y()) << 21) | (u(k.z()) << 42);
}

VoxelIndex::VoxelIndex(const std::vector<Eigen::Vector3f>& points,
                       const std::vector<std::uint32_t>& subset, double voxel_m)
    : voxel_m_(voxel_m) {
  const std::size_t n = subset.empty() ? points.size() : subset.size();
  lookup_.reserve(n / 4 + 16);
  for (std::size_t s = 0; s < n; ++s) {
    const std::uint32_t i = subset.empty() ? static_cast<std::uint32_t>(s) : subset[s];
    const Eigen::Vector3i k = (points[i].cast<double>() / voxel_m_).array().floor().cast<int>();
    const auto [it, inserted] = lookup_.try_emplace(Pack(k), Cells());
    if (inserted) {
      keys_.push_back(k);
      centroids_.push_back(Eigen::Vector3f::Zero());
      cell_points_.emplace_back();
    }
    cell_points_[it->second].push_back(i);
    centroids_[it->second] += points[i];
  }
  for (int c = 0; c < Cells(); ++c) centroids_[c] /= static_cast<float>(cell_points_[c].size());
}

int VoxelIndex::Find(const Eigen::Vector3f& p) const {
  const Eigen::Vector3i k = (p.cast<double>() / voxel_m_).array().floor().cast<int>();
  const auto it = lookup_.find(Pack(k));
  return it == lookup_.end() ? -1 : it->second;
}

std::vector<int> VoxelIndex::Neighbours(int cell, int steps) const {
  std::vector<int> out;
  const Eigen::Vector3i& k = keys_[cell];
  for (int dz = -steps; dz <= steps; ++dz)
    for (int dy = -steps; dy <= steps; ++dy)
      for (int dx = -steps; dx <= steps; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const auto it = lookup_.find(Pack(k + Eigen::Vector3i(dx, dy, dz)));
        if (it != lookup_.end()) out.push_back(it->second);
      }
  return out;
}

std::vector<std::vector<std::uint32_t>> EuclideanClusters(
    const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>& subset,
    double gap_m) {
  const VoxelIndex index(points, subset, gap_m);
  std::vector<int> component(static_cast<std::size_t>(index.Cells()), -1);
  std::vector<std::vector<std::uint32_t>> clusters;
  std::vector<int> stack;
  for (int c = 0; c < index.Cells(); ++c) {
    if (component[c] >= 0) continue;
    const int id = static_cast<int>(clusters.size());
    clusters.emplace_back();
    component[c] = id;
    stack.assign(1, c);
    while (!stack.empty()) {
      const int cur = stack.back();
      stack.pop_back();
      const auto& pts = index.Points(cur);
      clusters[id].insert(clusters[id].end(), pts.begin(), pts.end());
      for (const int nb : index.Neighbours(cur, 1)) {
        if (component[nb] >= 0) continue;
        component[nb] = id;
        stack.push_back(nb);
      }
    }
  }
  std::sort(clusters.begin(), clusters.end(),
            [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return clusters;
}

}  // namespace fieldslam::mappers::vegetation
