#include "mappers/vegetation/plant_split.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

namespace fieldslam::mappers::vegetation {

namespace {

struct Basins {
  std::vector<int> parent;
  std::vector<double> peak;
  int Find(int c) {
    while (parent[c] != c) c = parent[c] = parent[parent[c]];
    return c;
  }
};

}  // namespace

std::vector<std::vector<int>> SplitByPeaks(const std::vector<Eigen::Vector2d>& xy,
                                           const std::vector<double>& height, double cell_m,
                                           double min_persistence_m, double persistence_fraction) {
  std::vector<int> all(xy.size());
  std::iota(all.begin(), all.end(), 0);
  // Cells: the highest point of each.
  std::map<std::pair<long, long>, int> cell_of_key;
  std::vector<std::pair<long, long>> keys;
  std::vector<double> top;
  std::vector<int> cell_of_point(xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i) {
    const std::pair<long, long> k{static_cast<long>(std::floor(xy[i].x() / cell_m)),
                                  static_cast<long>(std::floor(xy[i].y() / cell_m))};
    const auto [it, fresh] = cell_of_key.try_emplace(k, static_cast<int>(keys.size()));
    if (fresh) {
      keys.push_back(k);
      top.push_back(height[i]);
    }
    top[static_cast<std::size_t>(it->second)] =
        std::max(top[static_cast<std::size_t>(it->second)], height[i]);
    cell_of_point[i] = it->second;
  }
  if (min_persistence_m <= 0.0 || keys.size() < 2) return {all};
  std::vector<int> order(keys.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return top[a] > top[b]; });
  Basins basins{std::vector<int>(keys.size(), -1), std::vector<double>(keys.size(), 0.0)};
  for (int c : order) {
    basins.parent[c] = c;
    basins.peak[c] = top[c];
    std::vector<int> roots;
    for (long dx = -1; dx <= 1; ++dx) {
      for (long dy = -1; dy <= 1; ++dy) {
        const auto it = cell_of_key.find({keys[c].first + dx, keys[c].second + dy});
        if (it == cell_of_key.end() || it->second == c || basins.parent[it->second] < 0) continue;
        const int r = basins.Find(it->second);
        if (std::find(roots.begin(), roots.end(), r) == roots.end()) roots.push_back(r);
      }
    }
    if (roots.empty()) continue;  // a new peak
    std::sort(roots.begin(), roots.end(),
              [&](int a, int b) { return basins.peak[a] > basins.peak[b]; });
    basins.parent[c] = roots.front();
    for (std::size_t k = 1; k < roots.size(); ++k) {
      const double peak = basins.peak[roots[k]];
      if (peak - top[c] < std::min(min_persistence_m, persistence_fraction * peak)) {
        basins.parent[roots[k]] = roots[0];
      }
    }
  }
  std::unordered_map<int, std::vector<int>> groups;
  for (std::size_t i = 0; i < xy.size(); ++i) {
    groups[basins.Find(cell_of_point[i])].push_back(static_cast<int>(i));
  }
  std::vector<std::pair<double, std::vector<int>>> by_peak;
  for (auto& [root, members] : groups) by_peak.emplace_back(basins.peak[root], std::move(members));
  std::sort(by_peak.begin(), by_peak.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::vector<int>> out;
  for (auto& g : by_peak) out.push_back(std::move(g.second));
  return out;
}

}  // namespace fieldslam::mappers::vegetation
