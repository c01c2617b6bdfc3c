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
///
/// A stem seen from many keyframes is smeared by their pose errors (a few cm between keyframes
/// of an estimated run): one keyframe's returns shifted sideways widen the stem's silhouette and
/// the refit grows the circle. With the keyframe of each return known, every keyframe also gets
/// an x-y offset (moving its returns and its origin together) with a zero-mean Gaussian prior of
/// `keyframe_sigma_m` (MAP: squared residuals over the noise variance, estimated as the start's
/// mean squared residual, plus |offset|^2 over keyframe_sigma_m^2); the offsets are eliminated
/// from each Levenberg-Marquardt step by the Schur complement (2 x 2 blocks), and the radius'
/// standard error is its marginal, s^2 (S^-1)_rr of the reduced normal matrix S.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mappers/vegetation/tree_circle_fit.hpp"
#include "mappers/vegetation/tree_pipeline.hpp"

namespace fieldslam::mappers::vegetation {

/// Returns and the sensor origins they were measured from (the cloud's frame).
struct RayPoints {
  std::vector<Eigen::Vector3f> points;   ///< Returns, m.
  std::vector<Eigen::Vector3f> origins;  ///< Sensor origin of each return, m.
  /// Keyframe of each return (empty: one rigid cloud, no per-keyframe offsets).
  std::vector<std::int64_t> keyframes;
};

/// The along-ray refit of `start` (x-y of returns and their origins; see the file comment), with
/// per-keyframe offsets when `keyframes` (one id per return) is given and keyframe_sigma_m > 0.
CircleFit RefineCircleAlongRays(const std::vector<Eigen::Vector2d>& points,
                                const std::vector<Eigen::Vector2d>& origins, const CircleFit& start,
                                double gate_m, const std::vector<std::int64_t>& keyframes = {},
                                double keyframe_sigma_m = 0.0);

/// Refits the DBH and stem position of every tree with a DBH on the returns within its
/// breast-height band (DEM height at the stem + breast_height_m +- band_m) and within the fitted
/// radius + gate of its axis; a refit that moves the centre or radius by more than the gate is
/// not taken. Returns the number of trees refitted.
std::size_t RefineDbhAlongRays(TreeResult& result, const RayPoints& rays,
                               const DbhOptions& options);

}  // namespace fieldslam::mappers::vegetation
