#include "frontends/visual/orb_extractor.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fieldslam::frontends::visual {

void ImageFeatures::Near(double u, double v, double radius, std::vector<int>* out) const {
  out->clear();
  if (grid_cols == 0) return;
  const int c0 = std::max(0, static_cast<int>(std::floor((u - radius) / grid_cell_px)));
  const int c1 = std::min(grid_cols - 1, static_cast<int>(std::floor((u + radius) / grid_cell_px)));
  const int r0 = std::max(0, static_cast<int>(std::floor((v - radius) / grid_cell_px)));
  const int r1 = std::min(grid_rows - 1, static_cast<int>(std::floor((v + radius) / grid_cell_px)));
  const double r2 = radius * radius;
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      for (int i : grid[static_cast<std::size_t>(r * grid_cols + c)]) {
        const double du = keypoints[i].pt.x - u;
        const double dv = keypoints[i].pt.y - v;
        if (du * du + dv * dv <= r2) out->push_back(i);
      }
    }
  }
}

OrbExtractor::OrbExtractor(const FeatureOptions& options) : options_(options) {
  orb_ = cv::ORB::create(options.num_features * options.oversampling,
                         static_cast<float>(options.scale_factor), options.num_levels,
                         options.edge_threshold, 0, 2, cv::ORB::HARRIS_SCORE, 31,
                         options.fast_threshold);
  level_scale_.resize(static_cast<std::size_t>(options.num_levels));
  for (int i = 0; i < options.num_levels; ++i) {
    level_scale_[static_cast<std::size_t>(i)] = std::pow(options.scale_factor, i);
  }
}

double OrbExtractor::LevelScale(int octave) const {
  const int o = std::clamp(octave, 0, static_cast<int>(level_scale_.size()) - 1);
  return level_scale_[static_cast<std::size_t>(o)];
}

ImageFeatures OrbExtractor::Extract(const cv::Mat& image) const {
  ImageFeatures f;
  f.width = image.cols;
  f.height = image.rows;
  std::vector<cv::KeyPoint> candidates;
  cv::Mat descriptors;
  orb_->detectAndCompute(image, cv::noArray(), candidates, descriptors);

  // Bucketing: the strongest `quota` of every cell, then the strongest of the rest.
  const int cell = options_.cell_size_px;
  const int cols = std::max(1, (image.cols + cell - 1) / cell);
  const int rows = std::max(1, (image.rows + cell - 1) / cell);
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(cols * rows));
  for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
    const auto& k = candidates[i];
    const int c = std::clamp(static_cast<int>(k.pt.x) / cell, 0, cols - 1);
    const int r = std::clamp(static_cast<int>(k.pt.y) / cell, 0, rows - 1);
    cells[static_cast<std::size_t>(r * cols + c)].push_back(i);
  }
  const auto stronger = [&](int a, int b) { return candidates[a].response > candidates[b].response; };
  const std::size_t budget = static_cast<std::size_t>(options_.num_features);
  const std::size_t quota = std::max<std::size_t>(1, budget / cells.size());
  std::vector<int> kept, rest;
  kept.reserve(budget);
  for (auto& c : cells) {
    const std::size_t n = std::min(quota, c.size());
    std::partial_sort(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(n), c.end(), stronger);
    kept.insert(kept.end(), c.begin(), c.begin() + static_cast<std::ptrdiff_t>(n));
    rest.insert(rest.end(), c.begin() + static_cast<std::ptrdiff_t>(n), c.end());
  }
  if (kept.size() > budget) {
    std::partial_sort(kept.begin(), kept.begin() + static_cast<std::ptrdiff_t>(budget), kept.end(),
                      stronger);
    kept.resize(budget);
  } else if (kept.size() < budget && !rest.empty()) {
    const std::size_t n = std::min(budget - kept.size(), rest.size());
    std::partial_sort(rest.begin(), rest.begin() + static_cast<std::ptrdiff_t>(n), rest.end(),
                      stronger);
    kept.insert(kept.end(), rest.begin(), rest.begin() + static_cast<std::ptrdiff_t>(n));
  }

  f.keypoints.reserve(kept.size());
  f.descriptors.reserve(kept.size());
  for (int i : kept) {
    f.keypoints.push_back(candidates[i]);
    Descriptor d;
    std::memcpy(d.data(), descriptors.ptr<std::uint8_t>(i), sizeof(Descriptor));
    f.descriptors.push_back(d);
  }
  f.grid_cols = std::max(1, (image.cols + f.grid_cell_px - 1) / f.grid_cell_px);
  f.grid_rows = std::max(1, (image.rows + f.grid_cell_px - 1) / f.grid_cell_px);
  f.grid.assign(static_cast<std::size_t>(f.grid_cols * f.grid_rows), {});
  for (int i = 0; i < static_cast<int>(f.keypoints.size()); ++i) {
    const auto& p = f.keypoints[i].pt;
    const int c = std::clamp(static_cast<int>(p.x) / f.grid_cell_px, 0, f.grid_cols - 1);
    const int r = std::clamp(static_cast<int>(p.y) / f.grid_cell_px, 0, f.grid_rows - 1);
    f.grid[static_cast<std::size_t>(r * f.grid_cols + c)].push_back(i);
  }
  return f;
}

}  // namespace fieldslam::frontends::visual
