#pragma once
/// Statistical outlier removal, as PCL's StatisticalOutlierRemoval defines it: for each point the
/// mean distance d_i to its k nearest neighbours; with m and s the mean and standard deviation of
/// d_i over the cloud, points with d_i > m + std_mul * s are outliers. The k-d tree is
/// nanoflann's (header-only, also used by frontends/loop), which gives PCL's result without
/// PCL's build weight.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mappers/terrain/terrain_options.hpp"

namespace fieldslam::mappers::terrain {

/// What the filter kept.
struct SorResult {
  std::vector<std::uint8_t> keep;  ///< 1 per kept point, 0 per outlier (input order).
  std::size_t outliers = 0;        ///< Points removed.
  double mean_distance_m = 0.0;    ///< m: mean of the mean neighbour distances.
  double threshold_m = 0.0;        ///< m + std_mul * s.
};

/// Runs the filter (all points kept when it is disabled or the cloud has <= k points).
SorResult StatisticalOutlierRemoval(const std::vector<Eigen::Vector3f>& points,
                                    const SorOptions& options);

}  // namespace fieldslam::mappers::terrain
