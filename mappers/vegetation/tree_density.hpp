#pragma once
/// The tree density map: a 2-D Gaussian kernel density estimate of the trees' planar centroids,
/// in trees per hectare,
///   rho(x, y) = 1e4 * sum_i N(x - x_i; 0, h_x^2) N(y - y_i; 0, h_y^2),
/// so that it integrates to the number of trees (less what the kernels spill outside the grid).
/// The bandwidths are the configured one on both axes, or Scott's rule per axis,
/// h = sigma * n^(-1/6) (d = 2: n^(-1/(d + 4))), raised to at least min_bandwidth_m (one tree, or
/// trees in a line, have no spread).

#include <Eigen/Core>
#include <vector>

#include "io/raster_io.hpp"
#include "mappers/vegetation/tree_options.hpp"

namespace fieldslam::mappers::vegetation {

/// The density raster and the bandwidths used.
struct TreeDensity {
  io::GridRaster raster;     ///< Trees per hectare.
  double bandwidth_x_m = 0;  ///< Kernel standard deviation along x, m.
  double bandwidth_y_m = 0;  ///< Kernel standard deviation along y, m.
};

/// Density of `trees` over the grid `like` (its geometry; its values are ignored).
TreeDensity KernelDensity(const std::vector<Eigen::Vector2d>& trees, const io::GridRaster& like,
                          const DensityOptions& options);

}  // namespace fieldslam::mappers::vegetation
