#pragma once
/// DBH refined with the LiDAR's noise model. A LiDAR's range noise lies along each return's ray,
/// radial to a stem only at its front and tangent at its flanks, so a circle fitted to the
/// returns' positions (noise normal to the circle assumed, tree_circle_fit.hpp) comes out small
/// when the noise is not small against the radius (3 cm on a 10 cm radius: about -2 cm of DBH).
/// Where each return's sensor origin is known (the run mapper: keyframe pose x T_body_lidar), the
/// circle is refitted on the residual along the ray, observed range minus the range at which the
/// ray meets the circle (the maximum-likelihood fit for range noise), by Levenberg-Marquardt
/// from the circle fit; residuals beyond a gate count as a constant (a truncated loss); a ray
/// that misses the circle uses its return's distance to the circle.

#include <Eigen/Core>
#include <vector>

#include "mappers/vegetation/tree_circle_fit.hpp"
#include "mappers/vegetation/tree_pipeline.hpp"

namespace fieldslam::mappers::vegetation {

/// Returns and the sensor origins they were measured from (the cloud's frame).
struct RayPoints {
  std::vector<Eigen::Vector3f> points;   ///< Returns, m.
  std::vector<Eigen::Vector3f> origins;  ///< Sensor origin of each return, m.
};

/// The along-ray refit of `start` (x-y of returns and their origins; see the file comment).
CircleFit RefineCircleAlongRays(const std::vector<Eigen::Vector2d>& points,
                                const std::vector<Eigen::Vector2d>& origins, const CircleFit& start,
                                double gate_m);

/// Refits the DBH and stem position of every tree with a DBH on the returns within its
/// breast-height band (DEM height at the stem + breast_height_m +- band_m) and within the fitted
/// radius + gate of its axis; a refit that moves the centre or radius by more than the gate is
/// not taken. Returns the number of trees refitted.
std::size_t RefineDbhAlongRays(TreeResult& result, const RayPoints& rays,
                               const DbhOptions& options);

}  // namespace fieldslam::mappers::vegetation
