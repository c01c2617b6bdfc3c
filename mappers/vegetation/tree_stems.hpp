#pragma once
/// Stem detection: the vegetation points of a height slice above the DEM, clustered (Euclidean,
/// tree_voxels.hpp); clusters whose x-y centres are close are merged (a stem cut by an
/// occlusion); a merged cluster with enough points, narrow (x-y extent) and tall enough (it
/// spans a fraction of the slice) is a stem. Each stem's position and diameter at breast height
/// come from a robust circle fit of its points in a band around breast height
/// (tree_circle_fit.hpp); where that band is too thin or the fit is rejected, the position is the
/// median of the stem's points and the DBH is left unknown (NaN).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mappers/vegetation/tree_circle_fit.hpp"
#include "mappers/vegetation/tree_options.hpp"

namespace fieldslam::mappers::vegetation {

/// One detected stem.
struct Stem {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< At breast height, m.
  double dbh_m = 0.0;           ///< Diameter at breast height, m; NaN when not fitted.
  CircleFit fit;                ///< The circle fit (converged = false when none was accepted).
  std::size_t band_points = 0;  ///< Points in the breast-height band.
  std::vector<std::uint32_t> points;  ///< The stem's slice points (indices into the cloud).
};

/// Stems and why the other slice clusters were not.
struct StemDetection {
  std::vector<Stem> stems;
  std::size_t slice_points = 0;     ///< Vegetation points in the slice.
  std::size_t clusters = 0;         ///< Clusters in the slice.
  std::size_t too_small = 0;        ///< Clusters with fewer than stem.min_points.
  std::size_t too_wide = 0;         ///< Clusters wider than stem.max_width_m.
  std::size_t too_short = 0;        ///< Clusters spanning less than min_vertical_fraction.
  double widest_cluster_m = 0.0;    ///< x-y extent of the widest cluster, m.
  std::size_t largest_cluster = 0;  ///< Points of the largest cluster.
  std::size_t dbh_fitted = 0;       ///< Stems with a DBH.
};

/// Finds stems among `points` whose heights above the DEM are `height` (same length).
StemDetection DetectStems(const std::vector<Eigen::Vector3f>& points,
                          const std::vector<float>& height, const TreeOptions& options);

}  // namespace fieldslam::mappers::vegetation
