#pragma once
/// Closed-form fit of the world-to-geo alignment from matched positions (Umeyama, "Least-squares
/// estimation of transformation parameters between two point patterns", PAMI 1991, without
/// scale), full or yaw-only (2-D Procrustes on x, y and the mean height difference).

#include <Eigen/Core>
#include <vector>

#include "core/se3.hpp"

namespace fieldslam::frontends::gnss {

/// A fitted alignment and how well it fits.
struct AlignmentFit {
  core::SE3 T_geo_world;  ///< p_geo ~ T_geo_world p_world.
  double rms_m = 0.0;     ///< RMS of the residuals, m.
  bool valid = false;     ///< False for too few or degenerate (collinear for full) positions.
};

/// Fits T_geo_world minimizing sum |p_geo - T p_world|^2.
AlignmentFit FitAlignment(const std::vector<Eigen::Vector3d>& p_world,
                          const std::vector<Eigen::Vector3d>& p_geo, bool yaw_only);

}  // namespace fieldslam::frontends::gnss
