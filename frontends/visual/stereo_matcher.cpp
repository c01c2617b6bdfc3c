#include "frontends/visual/stereo_matcher.hpp"

#include <algorithm>
#include <cmath>

namespace fieldslam::frontends::visual {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Sum of absolute differences of mean-removed (2w+1)^2 patches at (ul, v) and (ur, v).
float PatchSad(const cv::Mat& left, const cv::Mat& right, int ul, int ur, int v, int w,
               float left_mean) {
  float right_sum = 0.0f;
  for (int r = -w; r <= w; ++r) {
    const std::uint8_t* pr = right.ptr<std::uint8_t>(v + r) + ur;
    for (int c = -w; c <= w; ++c) right_sum += pr[c];
  }
  const float n = static_cast<float>((2 * w + 1) * (2 * w + 1));
  const float right_mean = right_sum / n;
  float sad = 0.0f;
  for (int r = -w; r <= w; ++r) {
    const std::uint8_t* pl = left.ptr<std::uint8_t>(v + r) + ul;
    const std::uint8_t* pr = right.ptr<std::uint8_t>(v + r) + ur;
    for (int c = -w; c <= w; ++c) {
      sad += std::abs((static_cast<float>(pl[c]) - left_mean) -
                      (static_cast<float>(pr[c]) - right_mean));
    }
  }
  return sad / n;
}

// Offset (px) of the minimum from the middle of three costs c1, c2, c3 one pixel
// apart (c2 the smallest): the vertex of the parabola through them, or the crossing of two
// lines of opposite slope, the steeper through the higher outer cost.
double SubpixelOffset(double c1, double c2, double c3, bool equiangular) {
  if (equiangular) {
    const double slope = std::max(c1, c3) - c2;
    return slope > 0.0 ? std::clamp(0.5 * (c1 - c3) / slope, -0.5, 0.5) : 0.0;
  }
  const double curvature = c1 + c3 - 2.0 * c2;
  return curvature > 0.0 ? std::clamp((c1 - c3) / (2.0 * curvature), -1.0, 1.0) : 0.0;
}

}  // namespace

StereoMatcher::StereoMatcher(const StereoMatchOptions& options, const RectifiedCamera& camera,
                             const OrbExtractor& extractor)
    : options_(options), camera_(camera), extractor_(extractor) {}

StereoMatches StereoMatcher::Match(const ImageFeatures& left, const ImageFeatures& right,
                                   const cv::Mat& left_image, const cv::Mat& right_image) const {
  const std::size_t n = left.size();
  StereoMatches out;
  out.u_right.assign(n, kNaN);
  out.points.assign(n, Eigen::Vector3d::Zero());
  if (n == 0 || right.size() == 0) return out;

  // Right keypoints by the rows they may match (band scaled with the level).
  const int rows = right.height;
  std::vector<std::vector<int>> by_row(static_cast<std::size_t>(rows));
  for (int j = 0; j < static_cast<int>(right.size()); ++j) {
    const auto& k = right.keypoints[j];
    const double band = options_.row_band_px * extractor_.LevelScale(k.octave);
    const int r0 = std::max(0, static_cast<int>(std::floor(k.pt.y - band)));
    const int r1 = std::min(rows - 1, static_cast<int>(std::ceil(k.pt.y + band)));
    for (int r = r0; r <= r1; ++r) by_row[static_cast<std::size_t>(r)].push_back(j);
  }
  const double fb = camera_.fx * camera_.baseline_m;
  const double max_disparity =
      options_.min_depth_m > 0.0 ? fb / options_.min_depth_m : static_cast<double>(left.width);
  const double min_disparity = std::max(
      options_.min_disparity_px, options_.max_depth_m > 0.0 ? fb / options_.max_depth_m : 0.0);

  // Descriptor matching along the row.
  std::vector<int> match(n, -1), distance(n, 0);
  std::vector<int> right_owner(right.size(), -1);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& kl = left.keypoints[i];
    const int row = static_cast<int>(std::lround(kl.pt.y));
    if (row < 0 || row >= rows) continue;
    int best = 257, second = 257, best_j = -1;
    for (int j : by_row[static_cast<std::size_t>(row)]) {
      const auto& kr = right.keypoints[j];
      if (std::abs(kr.octave - kl.octave) > 1) continue;
      const double d = kl.pt.x - kr.pt.x;
      if (d < min_disparity || d > max_disparity) continue;
      const int h = Hamming(left.descriptors[i], right.descriptors[j]);
      if (h < best) {
        second = best;
        best = h;
        best_j = j;
      } else if (h < second) {
        second = h;
      }
    }
    if (best_j < 0 || best > options_.max_hamming) continue;
    if (second <= 256 && static_cast<double>(best) >= options_.ratio * second) continue;
    const int owner = right_owner[static_cast<std::size_t>(best_j)];
    if (owner >= 0) {
      if (distance[static_cast<std::size_t>(owner)] <= best) continue;
      match[static_cast<std::size_t>(owner)] = -1;
    }
    right_owner[static_cast<std::size_t>(best_j)] = static_cast<int>(i);
    match[i] = best_j;
    distance[i] = best;
  }

  // Subpixel refinement by SAD along the row, then triangulation.
  const int w = options_.subpixel_half_window;
  const int search = options_.subpixel_search_px;
  const bool equiangular = options_.subpixel_fit == "equiangular";
  std::vector<float> cost(n, -1.0f);
  std::vector<float> costs(static_cast<std::size_t>(2 * search + 1));
  for (std::size_t i = 0; i < n; ++i) {
    if (match[i] < 0) continue;
    const auto& kl = left.keypoints[i];
    const auto& kr = right.keypoints[static_cast<std::size_t>(match[i])];
    double ul = kl.pt.x, ur = kr.pt.x;
    if (w > 0) {
      const int iu = static_cast<int>(std::lround(kl.pt.x));
      const int iv = static_cast<int>(std::lround(kl.pt.y));
      const int ir = static_cast<int>(std::lround(kr.pt.x));
      if (iv - w < 0 || iv + w >= left_image.rows || iu - w < 0 || iu + w >= left_image.cols ||
          ir - search - w < 0 || ir + search + w >= right_image.cols) {
        continue;
      }
      float left_sum = 0.0f;
      for (int r = -w; r <= w; ++r) {
        const std::uint8_t* pl = left_image.ptr<std::uint8_t>(iv + r) + iu;
        for (int c = -w; c <= w; ++c) left_sum += pl[c];
      }
      const float left_mean = left_sum / static_cast<float>((2 * w + 1) * (2 * w + 1));
      int best_k = 0;
      for (int k = -search; k <= search; ++k) {
        const float s = PatchSad(left_image, right_image, iu, ir + k, iv, w, left_mean);
        costs[static_cast<std::size_t>(k + search)] = s;
        if (s < costs[static_cast<std::size_t>(best_k + search)] || k == -search) best_k = k;
      }
      if (best_k == -search || best_k == search) continue;
      const double c1 = costs[static_cast<std::size_t>(best_k + search - 1)];
      const double c2 = costs[static_cast<std::size_t>(best_k + search)];
      const double c3 = costs[static_cast<std::size_t>(best_k + search + 1)];
      const double delta = SubpixelOffset(c1, c2, c3, equiangular);
      ul = iu;
      ur = ir + best_k + delta;
      cost[i] = static_cast<float>(c2);
    }
    const double d = ul - ur;
    if (d < min_disparity || d > max_disparity) continue;
    // The keypoint keeps its own column; the disparity moves the right column with it.
    out.u_right[i] = kl.pt.x - d;
    out.points[i] = Triangulate(camera_, kl.pt.x, kl.pt.y, d);
  }

  // Reject patches that fit much worse than the typical one.
  if (w > 0) {
    std::vector<float> valid;
    for (std::size_t i = 0; i < n; ++i) {
      if (out.Has(i)) valid.push_back(cost[i]);
    }
    if (!valid.empty()) {
      std::nth_element(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(valid.size() / 2),
                       valid.end());
      const float limit = 2.1f * std::max(valid[valid.size() / 2], 1.0f);
      for (std::size_t i = 0; i < n; ++i) {
        if (out.Has(i) && cost[i] > limit) out.u_right[i] = kNaN;
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) out.count += out.Has(i) ? 1 : 0;
  return out;
}

}  // namespace fieldslam::frontends::visual
