#include "mappers/vegetation/tree_stems.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "mappers/vegetation/tree_voxels.hpp"

namespace fieldslam::mappers::vegetation {
namespace {

constexpr std::size_t kMaxFitPoints = 3000;  // band points beyond this are thinned for RANSAC

/// x-y extent, height span and centre of a cluster.
struct ClusterShape {
  double width_m = 0.0;
  double span_m = 0.0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
};

ClusterShape Shape(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& height,
                   const std::vector<std::uint32_t>& cluster) {
  Eigen::Vector2f lo = Eigen::Vector2f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  float h_lo = std::numeric_limits<float>::max(), h_hi = -h_lo;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const std::uint32_t i : cluster) {
    lo = lo.cwiseMin(points[i].head<2>());
    hi = hi.cwiseMax(points[i].head<2>());
    h_lo = std::min(h_lo, height[i]);
    h_hi = std::max(h_hi, height[i]);
    sum += points[i].head<2>().cast<double>();
  }
  ClusterShape s;
  s.width_m = (hi - lo).maxCoeff();
  s.span_m = h_hi - h_lo;
  s.center = sum / static_cast<double>(cluster.size());
  return s;
}

/// Accepted clusters whose centres are within `distance` are merged (union-find).
std::vector<std::vector<std::uint32_t>> MergeClose(std::vector<std::vector<std::uint32_t>> stems,
                                                   const std::vector<Eigen::Vector2d>& centers,
                                                   double distance) {
  std::vector<std::size_t> parent(stems.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&parent](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (std::size_t i = 0; i < stems.size(); ++i)
    for (std::size_t j = i + 1; j < stems.size(); ++j)
      if ((centers[i] - centers[j]).norm() < distance) parent[root(j)] = root(i);
  std::vector<std::vector<std::uint32_t>> merged;
  std::vector<int> slot(stems.size(), -1);
  for (std::size_t i = 0; i < stems.size(); ++i) {
    const std::size_t r = root(i);
    if (slot[r] < 0) {
      slot[r] = static_cast<int>(merged.size());
      merged.emplace_back();
    }
    auto& m = merged[static_cast<std::size_t>(slot[r])];
    m.insert(m.end(), stems[i].begin(), stems[i].end());
  }
  return merged;
}

Eigen::Vector2d MedianXy(std::vector<Eigen::Vector2d> xy) {
  const auto mid = xy.begin() + static_cast<std::ptrdiff_t>(xy.size() / 2);
  Eigen::Vector2d m;
  for (int a = 0; a < 2; ++a) {
    std::nth_element(
        xy.begin(), mid, xy.end(),
        [a](const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return p[a] < q[a]; });
    m[a] = (*mid)[a];
  }
  return m;
}

/// Position and DBH of one stem from its breast-height band.
Stem FitStem(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& height,
             std::vector<std::uint32_t> cluster, const DbhOptions& o, std::uint64_t seed) {
  Stem stem;
  std::vector<Eigen::Vector2d> band, all;
  for (const std::uint32_t i : cluster) {
    all.push_back(points[i].head<2>().cast<double>());
    if (std::abs(height[i] - o.breast_height_m) <= o.band_m) band.push_back(all.back());
  }
  stem.points = std::move(cluster);
  stem.band_points = band.size();
  stem.dbh_m = std::numeric_limits<double>::quiet_NaN();
  stem.position = MedianXy(band.size() >= 3 ? band : all);
  if (band.size() < static_cast<std::size_t>(o.min_points)) return stem;
  if (band.size() > kMaxFitPoints) {
    std::vector<Eigen::Vector2d> thin;
    const double step = static_cast<double>(band.size()) / kMaxFitPoints;
    for (std::size_t k = 0; k < kMaxFitPoints; ++k)
      thin.push_back(band[static_cast<std::size_t>(static_cast<double>(k) * step)]);
    band.swap(thin);
  }
  CircleFitOptions co;
  co.inlier_m = o.inlier_m;
  co.ransac_iterations = o.ransac_iterations;
  co.max_radius_m = 0.5 * o.max_dbh_m;
  co.seed = seed;
  const CircleFit fit = FitCircle(band, co);
  const bool near = fit.converged && (fit.center - stem.position).norm() < o.max_dbh_m;
  if (!near || fit.inliers < static_cast<std::size_t>(o.min_points) || fit.arc_deg < o.min_arc_deg)
    return stem;
  // The centre stays the position; a short arc of a noisy stem fits circles of many sizes, so
  // the DBH is kept only when the fit determines it.
  stem.fit = fit;
  stem.position = fit.center;
  if (2.0 * fit.radius_sigma_m <= o.max_dbh_sigma_m) stem.dbh_m = 2.0 * fit.radius_m;
  return stem;
}

}  // namespace

StemDetection DetectStems(const std::vector<Eigen::Vector3f>& points,
                          const std::vector<float>& height, const TreeOptions& options) {
  const StemOptions& o = options.stem;
  StemDetection out;
  std::vector<std::uint32_t> slice;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (height[i] >= o.slice_min_m && height[i] <= o.slice_max_m)
      slice.push_back(static_cast<std::uint32_t>(i));
  out.slice_points = slice.size();
  if (slice.empty()) return out;
  std::vector<std::vector<std::uint32_t>> clusters = EuclideanClusters(points, slice, o.gap_m);
  out.clusters = clusters.size();
  out.largest_cluster = clusters.front().size();
  // Pieces of one stem cut by an occlusion (a bush, a nearer stem) share their x-y centre:
  // merge them before judging their height span.
  std::vector<Eigen::Vector2d> centers;
  for (const auto& c : clusters) centers.push_back(Shape(points, height, c).center);
  clusters = MergeClose(std::move(clusters), centers, o.merge_distance_m);
  std::vector<std::vector<std::uint32_t>> accepted;
  const double slice_h = std::max(1e-6, o.slice_max_m - o.slice_min_m);
  for (auto& c : clusters) {
    if (c.size() < static_cast<std::size_t>(o.min_points)) {
      ++out.too_small;
      continue;
    }
    const ClusterShape s = Shape(points, height, c);
    out.widest_cluster_m = std::max(out.widest_cluster_m, s.width_m);
    if (s.width_m > o.max_width_m) {
      ++out.too_wide;
    } else if (s.span_m < o.min_vertical_fraction * slice_h) {
      ++out.too_short;
    } else {
      accepted.push_back(std::move(c));
    }
  }
  for (std::size_t k = 0; k < accepted.size(); ++k) {
    out.stems.push_back(FitStem(points, height, std::move(accepted[k]), options.dbh, k + 1));
    out.dbh_fitted += std::isfinite(out.stems.back().dbh_m) ? 1 : 0;
  }
  return out;
}

}  // namespace fieldslam::mappers::vegetation
