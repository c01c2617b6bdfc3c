#pragma once
/// The online global graph's pose graph (global_graph.hpp): as a keyframe leaves the window, the
/// window's knowledge of it and its successor is summarized as one relative pose between them,
/// with the information of their joint marginal in the window (the covariance of the relative
/// pose, J Σ Jᵀ). Odometry, IMU intervals, landmarks and priors between them all enter through
/// that one edge, so an online solve is a pose graph of summary edges, loop closures, the gauge
/// prior and the GNSS positions: a few milliseconds per thousand keyframes instead of the full
/// archive's IMU and landmark factors. The final batch still solves the full archive.

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "backends/sliding_window_types.hpp"
#include "core/se3.hpp"

namespace fieldslam::backends {

/// The covariance of the relative pose T_a^-1 T_b ([dt (m, in a), dphi (rad)]) that the joint
/// tangent covariance of the two poses implies; nullopt when it is not positive definite.
std::optional<core::Matrix6d> RelativePoseCovariance(const double* pose_a, const double* pose_b,
                                                     const Eigen::Matrix<double, 12, 12>& joint);

/// The relative pose from keyframe `a` to `b` at their current values (7-value pose blocks
/// [t, q]), weighted by the inverse covariance of the relative pose that their joint tangent
/// covariance `joint` ([dt_a, dphi_a, dt_b, dphi_b]) implies. nullopt when that covariance is
/// not positive definite.
std::optional<WindowFactor> SummarizeRelativePose(std::int64_t a, const double* pose_a,
                                                  std::int64_t b, const double* pose_b,
                                                  const Eigen::Matrix<double, 12, 12>& joint);

/// The same edge with a fixed isotropic uncertainty, when the window has no joint covariance
/// (covariances off, or singular).
WindowFactor FixedRelativePose(std::int64_t a, const core::SE3& T_world_a, std::int64_t b,
                               const core::SE3& T_world_b, double sigma_m, double sigma_rad);

}  // namespace fieldslam::backends
