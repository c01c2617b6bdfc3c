#include "mappers/terrain/outlier_filter.hpp"

#include <cmath>
#include <nanoflann.hpp>

namespace fieldslam::mappers::terrain {
namespace {

/// nanoflann's view of the points.
struct CloudAdaptor {
  const std::vector<Eigen::Vector3f>& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>,
                                        CloudAdaptor, 3, std::uint32_t>;

}  // namespace

SorResult StatisticalOutlierRemoval(const std::vector<Eigen::Vector3f>& points,
                                    const SorOptions& options) {
  SorResult out;
  out.keep.assign(points.size(), 1);
  const std::size_t k = static_cast<std::size_t>(std::max(1, options.k));
  if (!options.enabled || points.size() <= k) return out;
  const CloudAdaptor cloud{points};
  KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  std::vector<double> mean_d(points.size(), 0.0);
  std::vector<std::uint32_t> idx(k + 1);
  std::vector<float> d2(k + 1);
  double sum = 0.0;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t n = tree.knnSearch(points[i].data(), k + 1, idx.data(), d2.data());
    double s = 0.0;
    int used = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (idx[j] == i) continue;  // the point itself
      s += std::sqrt(static_cast<double>(d2[j]));
      if (++used == static_cast<int>(k)) break;
    }
    mean_d[i] = used > 0 ? s / used : 0.0;
    sum += mean_d[i];
    sum2 += mean_d[i] * mean_d[i];
  }
  const double n = static_cast<double>(points.size());
  out.mean_distance_m = sum / n;
  const double var = std::max(0.0, sum2 / n - out.mean_distance_m * out.mean_distance_m);
  out.threshold_m = out.mean_distance_m + options.std_mul * std::sqrt(var);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (mean_d[i] > out.threshold_m) {
      out.keep[i] = 0;
      ++out.outliers;
    }
  }
  return out;
}

}  // namespace fieldslam::mappers::terrain
