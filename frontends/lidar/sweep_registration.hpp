#pragma once
/// Continuous-time scan-to-map registration of one sweep (after CT-ICP, Dellenbach et al.
/// 2022): the unknowns are the sensor poses at the sweep's begin B (the scan stamp) and end E
/// (the latest return), 12 DoF. A return at time t, alpha = t / duration, is placed in the map
/// by B Exp(alpha Log(B^-1 E)), i.e. a constant body twist within the sweep estimated from the
/// sweep itself, so an accelerating sensor is deskewed with its own motion rather than the
/// previous interval's (constant velocity lags by half an interval: 21 mm at 4.2 m/s^2 and
/// 10 Hz, measured on the moving Ouster in docs/LIDAR.md).
///
/// Residuals are the point-to-plane ones of registration.hpp (planar map voxels, Geman-McClure
/// kernel); the Jacobian of a return is [(1 - alpha) J, alpha J] with J = [n; x x n] for left
/// perturbations Exp(d) B, Exp(d) E (first order in the sweep's relative motion). A weak prior
/// ties B to `begin_prior` (the previous sweep's end, CT-ICP's location consistency), weight
/// begin_weight per match, rotation scaled by the RMS range (unit-free). A second weak prior ties
/// the sweep's displacement to the sensor's mean velocity since the last scan: E.t - B.t =
/// (B.t - previous) duration / dt, weight velocity_weight per match (unit-free, m residuals).
/// Without either, the begin/end difference modes are held by the returns alone. The step is solved
/// by solution remapping over the 12x12 system as RemappedStep (registration.cpp): directions whose
/// normalized eigenvalue is below remap_fraction keep the guess.

#include <Eigen/Core>
#include <vector>

#include "core/se3.hpp"
#include "frontends/lidar/deskew.hpp"
#include "frontends/lidar/registration.hpp"
#include "frontends/lidar/voxel_hash_map.hpp"

namespace fieldslam::frontends::lidar {

/// The weak priors of a sweep registration.
struct SweepPrior {
  core::SE3 T_map_begin;      ///< Expected begin pose (previous sweep's end), map frame.
  double begin_weight = 0.0;  ///< Weight per match, 1 (0: no prior).
  /// The sensor's position at the last scan's stamp, map frame, m.
  Eigen::Vector3d previous_position = Eigen::Vector3d::Zero();
  double interval_ratio = 0.0;   ///< The sweep's duration / the time since the last scan, 1.
  double velocity_weight = 0.0;  ///< Weight per match of the velocity prior, 1 (0: none).
};

/// The outcome of one sweep registration.
struct SweepRegistrationResult {
  core::SE3 T_map_begin;        ///< Pose at the scan stamp.
  core::SE3 T_map_end;          ///< Pose at stamp + duration_s.
  double duration_s = 0.0;      ///< The sweep's latest return time, s.
  bool converged = false;       ///< |dx| fell below the threshold before max_iterations.
  int iterations = 0;           ///< Gauss-Newton steps taken.
  std::size_t inliers = 0;      ///< Correspondences of the last step.
  double rms_residual_m = 0.0;  ///< RMS distance of the last step's correspondences, m.

  /// Body twist of the sweep, Log(B^-1 E) / duration (m/s, rad/s; zero for no duration).
  core::Vector6d Twist() const;
};

/// Registers the timed `source` (LiDAR frame at each return's time) against `map` from the
/// guesses `begin`, `end`. An empty map, an empty source or a zero duration returns the guesses.
SweepRegistrationResult AlignSweepToMap(const TimedPoints& source, const VoxelHashMap& map,
                                        const core::SE3& begin, const core::SE3& end,
                                        const IcpRadii& radii, const RegistrationOptions& options,
                                        const SweepPrior& prior);

}  // namespace fieldslam::frontends::lidar
