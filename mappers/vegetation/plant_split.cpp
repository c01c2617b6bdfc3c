#include "mappers/vegetation/plant_split.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <unordered_map>

namespace fieldslam::mappers::vegetation {

namespace {

// Union-find over cells; `peak` is the highest top of each set (SplitByPeaks).
struct Basins {
  std::vector<int> parent;
  std::vector<double> peak;
  int Find(int c) {
    while (parent[c] != c) c = parent[c] = parent[parent[c]];
    return c;
  }
};

// The top surface of a cluster: one cell per occupied grid square, its highest point's height.
struct TopSurface {
  std::map<std::pair<long, long>, int> cell_of_key;
  std::vector<std::pair<long, long>> keys;
  std::vector<double> top;
  std::vector<int> cell_of_point;

  TopSurface(const std::vector<Eigen::Vector2d>& xy, const std::vector<double>& height,
             double cell_m)
      : cell_of_point(xy.size()) {
    for (std::size_t i = 0; i < xy.size(); ++i) {
      const std::pair<long, long> k{static_cast<long>(std::floor(xy[i].x() / cell_m)),
                                    static_cast<long>(std::floor(xy[i].y() / cell_m))};
      const auto [it, fresh] = cell_of_key.try_emplace(k, static_cast<int>(keys.size()));
      if (fresh) {
        keys.push_back(k);
        top.push_back(height[i]);
      }
      const auto c = static_cast<std::size_t>(it->second);
      top[c] = std::max(top[c], height[i]);
      cell_of_point[i] = it->second;
    }
  }
  std::size_t size() const { return keys.size(); }
  // The 8 neighbours of cell c that exist (cell indices).
  std::vector<int> Neighbours(int c) const {
    std::vector<int> out;
    for (long dx = -1; dx <= 1; ++dx) {
      for (long dy = -1; dy <= 1; ++dy) {
        if (dx == 0 && dy == 0) continue;
        const auto it = cell_of_key.find({keys[c].first + dx, keys[c].second + dy});
        if (it != cell_of_key.end()) out.push_back(it->second);
      }
    }
    return out;
  }
  // Point indices grouped by the label of their cell (labels 0..n-1), in label order.
  std::vector<std::vector<int>> Groups(const std::vector<int>& label_of_cell, int n) const {
    std::vector<std::vector<int>> out(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < cell_of_point.size(); ++i) {
      out[static_cast<std::size_t>(label_of_cell[cell_of_point[i]])].push_back(static_cast<int>(i));
    }
    return out;
  }
};

}  // namespace

std::vector<std::vector<int>> SplitAtJumps(const std::vector<Eigen::Vector2d>& xy,
                                           const std::vector<double>& height, double cell_m,
                                           double max_jump_m) {
  std::vector<int> all(xy.size());
  std::iota(all.begin(), all.end(), 0);
  const TopSurface s(xy, height, cell_m);
  if (max_jump_m <= 0.0 || s.size() < 9) return {all};
  // Terraces: cells joined to the 8-neighbours whose tops differ by at most max_jump_m.
  Basins sets{std::vector<int>(s.size()), {}};
  std::iota(sets.parent.begin(), sets.parent.end(), 0);
  for (std::size_t c = 0; c < s.size(); ++c) {
    for (int n : s.Neighbours(static_cast<int>(c))) {
      if (std::abs(s.top[c] - s.top[n]) <= max_jump_m) {
        sets.parent[sets.Find(static_cast<int>(c))] = sets.Find(n);
      }
    }
  }
  const int summit = static_cast<int>(std::max_element(s.top.begin(), s.top.end()) - s.top.begin());
  // A terrace other than the summit's with a core cell is a plant of its own (label 1, 2, ...);
  // every other cell stays with the summit's (label 0).
  std::map<int, int> label_of_terrace;
  for (std::size_t c = 0; c < s.size(); ++c) {
    const int t = sets.Find(static_cast<int>(c));
    if (t == sets.Find(summit) || label_of_terrace.count(t)) continue;
    const std::vector<int> n = s.Neighbours(static_cast<int>(c));
    const bool core =
        n.size() == 8 && std::all_of(n.begin(), n.end(), [&](int k) { return sets.Find(k) == t; });
    if (core) label_of_terrace.emplace(t, static_cast<int>(label_of_terrace.size()) + 1);
  }
  if (label_of_terrace.empty()) return {all};
  std::vector<int> label(s.size(), 0);
  for (std::size_t c = 0; c < s.size(); ++c) {
    const auto it = label_of_terrace.find(sets.Find(static_cast<int>(c)));
    if (it != label_of_terrace.end()) label[c] = it->second;
  }
  return s.Groups(label, static_cast<int>(label_of_terrace.size()) + 1);
}

std::vector<std::vector<int>> SplitByPeaks(const std::vector<Eigen::Vector2d>& xy,
                                           const std::vector<double>& height, double cell_m,
                                           double min_persistence_m, double persistence_fraction) {
  std::vector<int> all(xy.size());
  std::iota(all.begin(), all.end(), 0);
  const TopSurface s(xy, height, cell_m);
  if (min_persistence_m <= 0.0 || s.size() < 2) return {all};
  const std::vector<double>& top = s.top;
  std::vector<int> order(s.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return top[a] > top[b]; });
  Basins basins{std::vector<int>(s.size(), -1), std::vector<double>(s.size(), 0.0)};
  for (int c : order) {
    basins.parent[c] = c;
    basins.peak[c] = top[c];
    std::vector<int> roots;
    for (int n : s.Neighbours(c)) {
      if (basins.parent[n] < 0) continue;
      const int r = basins.Find(n);
      if (std::find(roots.begin(), roots.end(), r) == roots.end()) roots.push_back(r);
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
    groups[basins.Find(s.cell_of_point[i])].push_back(static_cast<int>(i));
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
