#include "frontends/visual/orb_extractor.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

namespace fieldslam::frontends::visual {
namespace {

constexpr int kHalfPatch = 15;  // ORB's 31 x 31 patch.

}  // namespace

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
        const double du = keypoints[static_cast<std::size_t>(i)].pt.x - u;
        const double dv = keypoints[static_cast<std::size_t>(i)].pt.y - v;
        if (du * du + dv * dv <= r2) out->push_back(i);
      }
    }
  }
}

OrbExtractor::OrbExtractor(const FeatureOptions& options) : options_(options) {
  orb_ = cv::ORB::create(options.num_features, static_cast<float>(options.scale_factor), 1,
                         options.edge_threshold, 0, 2, cv::ORB::HARRIS_SCORE, 2 * kHalfPatch + 1,
                         options.fast_threshold);
  level_scale_.resize(static_cast<std::size_t>(options.num_levels));
  for (int i = 0; i < options.num_levels; ++i) {
    level_scale_[static_cast<std::size_t>(i)] = std::pow(options.scale_factor, i);
  }
  // Row half-widths of a symmetric discrete circle of radius 15 (as ORB's IC_Angle).
  umax_.assign(kHalfPatch + 2, 0);
  const int vmax = static_cast<int>(std::floor(kHalfPatch * std::sqrt(2.0) / 2 + 1));
  const int vmin = static_cast<int>(std::ceil(kHalfPatch * std::sqrt(2.0) / 2));
  for (int v = 0; v <= vmax; ++v) {
    umax_[static_cast<std::size_t>(v)] = static_cast<int>(
        std::lround(std::sqrt(static_cast<double>(kHalfPatch * kHalfPatch - v * v))));
  }
  for (int v = kHalfPatch, v0 = 0; v >= vmin; --v) {
    while (umax_[static_cast<std::size_t>(v0)] == umax_[static_cast<std::size_t>(v0 + 1)]) ++v0;
    umax_[static_cast<std::size_t>(v)] = v0;
    ++v0;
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
  const int levels = options_.num_levels;
  const int edge = options_.edge_threshold;

  // Pyramid (the sizes cv::ORB uses) and FAST corners per level, in level-0 coordinates.
  std::vector<cv::Mat> pyramid(static_cast<std::size_t>(levels));
  pyramid[0] = image;
  for (int l = 1; l < levels; ++l) {
    const double s = level_scale_[static_cast<std::size_t>(l)];
    const cv::Size size(static_cast<int>(std::lround(image.cols / s)),
                        static_cast<int>(std::lround(image.rows / s)));
    cv::resize(pyramid[static_cast<std::size_t>(l - 1)], pyramid[static_cast<std::size_t>(l)], size,
               0, 0, cv::INTER_LINEAR);
  }
  const int cell = options_.cell_size_px;
  const int cols = std::max(1, (image.cols + cell - 1) / cell);
  const int rows = std::max(1, (image.rows + cell - 1) / cell);
  std::vector<cv::KeyPoint> candidates;
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(cols * rows));
  const float fedge = static_cast<float>(edge);
  auto add = [&](cv::KeyPoint k, int level, float ox, float oy) {
    const float s = static_cast<float>(level_scale_[static_cast<std::size_t>(level)]);
    const cv::Mat& img = pyramid[static_cast<std::size_t>(level)];
    k.pt.x += ox;
    k.pt.y += oy;
    // Inside the border on its level and on level 0 (cv::ORB's compute drops the latter).
    if (k.pt.x < fedge || k.pt.y < fedge || k.pt.x >= static_cast<float>(img.cols) - fedge ||
        k.pt.y >= static_cast<float>(img.rows) - fedge) {
      return;
    }
    k.octave = level;
    k.size = static_cast<float>(2 * kHalfPatch + 1) * s;
    k.pt *= s;
    if (k.pt.x < fedge || k.pt.y < fedge || k.pt.x >= static_cast<float>(image.cols) - fedge ||
        k.pt.y >= static_cast<float>(image.rows) - fedge) {
      return;
    }
    const int c = std::clamp(static_cast<int>(k.pt.x) / cell, 0, cols - 1);
    const int r = std::clamp(static_cast<int>(k.pt.y) / cell, 0, rows - 1);
    cells[static_cast<std::size_t>(r * cols + c)].push_back(static_cast<int>(candidates.size()));
    candidates.push_back(k);
  };
  std::vector<cv::KeyPoint> corners;
  for (int l = 0; l < levels; ++l) {
    cv::FAST(pyramid[static_cast<std::size_t>(l)], corners, options_.fast_threshold, true);
    for (const auto& k : corners) add(k, l, 0.0f, 0.0f);
  }
  // Weak-texture cells: FAST again at the lower threshold on level 0 inside the cell.
  if (options_.min_fast_threshold > 0 && options_.min_fast_threshold < options_.fast_threshold) {
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        if (!cells[static_cast<std::size_t>(r * cols + c)].empty()) continue;
        const int x0 = std::max(edge - 3, c * cell - 3), y0 = std::max(edge - 3, r * cell - 3);
        const int x1 = std::min(image.cols - edge + 3, (c + 1) * cell + 3);
        const int y1 = std::min(image.rows - edge + 3, (r + 1) * cell + 3);
        if (x1 - x0 < 7 || y1 - y0 < 7) continue;
        cv::FAST(image(cv::Rect(x0, y0, x1 - x0, y1 - y0)), corners, options_.min_fast_threshold,
                 true);
        for (const auto& k : corners) add(k, 0, static_cast<float>(x0), static_cast<float>(y0));
      }
    }
  }

  // Bucketing: the strongest `quota` of every cell, then the strongest of the rest.
  const auto stronger = [&](int a, int b) {
    return candidates[static_cast<std::size_t>(a)].response >
           candidates[static_cast<std::size_t>(b)].response;
  };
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

  // Orientation by the intensity centroid of the circular patch on the keypoint's level.
  std::vector<cv::KeyPoint> keypoints;
  keypoints.reserve(kept.size());
  for (int i : kept) {
    cv::KeyPoint k = candidates[static_cast<std::size_t>(i)];
    const cv::Mat& img = pyramid[static_cast<std::size_t>(k.octave)];
    const float s = static_cast<float>(level_scale_[static_cast<std::size_t>(k.octave)]);
    const int x = static_cast<int>(std::lround(k.pt.x / s));
    const int y = static_cast<int>(std::lround(k.pt.y / s));
    const int step = static_cast<int>(img.step1());
    const std::uint8_t* center = img.ptr<std::uint8_t>(y) + x;
    int m01 = 0, m10 = 0;
    for (int u = -kHalfPatch; u <= kHalfPatch; ++u) m10 += u * center[u];
    for (int v = 1; v <= kHalfPatch; ++v) {
      int v_sum = 0;
      const int d = umax_[static_cast<std::size_t>(v)];
      for (int u = -d; u <= d; ++u) {
        const int above = center[u - v * step], below = center[u + v * step];
        v_sum += below - above;
        m10 += u * (below + above);
      }
      m01 += v * v_sum;
    }
    k.angle = cv::fastAtan2(static_cast<float>(m01), static_cast<float>(m10));
    keypoints.push_back(k);
  }

  // Descriptors level by level on our own pyramid images (a one-level cv::ORB: no second
  // pyramid), keypoints in that level's pixels; compute() drops none (they are inside the border).
  f.keypoints.reserve(keypoints.size());
  f.descriptors.reserve(keypoints.size());
  std::vector<cv::KeyPoint> level_keypoints;
  cv::Mat descriptors;
  for (int l = 0; l < levels; ++l) {
    const float s = static_cast<float>(level_scale_[static_cast<std::size_t>(l)]);
    level_keypoints.clear();
    for (const auto& k : keypoints) {
      if (k.octave != l) continue;
      cv::KeyPoint kl = k;
      kl.pt *= 1.0f / s;
      kl.octave = 0;
      kl.size = static_cast<float>(2 * kHalfPatch + 1);
      level_keypoints.push_back(kl);
    }
    if (level_keypoints.empty()) continue;
    orb_->compute(pyramid[static_cast<std::size_t>(l)], level_keypoints, descriptors);
    for (int i = 0; i < static_cast<int>(level_keypoints.size()); ++i) {
      cv::KeyPoint k = level_keypoints[static_cast<std::size_t>(i)];
      k.pt *= s;
      k.octave = l;
      k.size = static_cast<float>(2 * kHalfPatch + 1) * s;
      f.keypoints.push_back(k);
      Descriptor d;
      std::memcpy(d.data(), descriptors.ptr<std::uint8_t>(i), sizeof(Descriptor));
      f.descriptors.push_back(d);
    }
  }
  f.grid_cols = std::max(1, (image.cols + f.grid_cell_px - 1) / f.grid_cell_px);
  f.grid_rows = std::max(1, (image.rows + f.grid_cell_px - 1) / f.grid_cell_px);
  f.grid.assign(static_cast<std::size_t>(f.grid_cols * f.grid_rows), {});
  for (int i = 0; i < static_cast<int>(f.keypoints.size()); ++i) {
    const auto& p = f.keypoints[static_cast<std::size_t>(i)].pt;
    const int c = std::clamp(static_cast<int>(p.x) / f.grid_cell_px, 0, f.grid_cols - 1);
    const int r = std::clamp(static_cast<int>(p.y) / f.grid_cell_px, 0, f.grid_rows - 1);
    f.grid[static_cast<std::size_t>(r * f.grid_cols + c)].push_back(i);
  }
  return f;
}

}  // namespace fieldslam::frontends::visual
