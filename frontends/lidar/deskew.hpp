#pragma once
/// Timed points and the deskew maps applied to them: the continuous-time deskew works on
/// downsampled points that keep their measurement time, so a sweep can be re-deskewed with a
/// new motion without preprocessing the full scan again.
///
/// A return measured at t (s after the scan stamp) is mapped to the sensor frame at the stamp
/// by p_0 = T_stamp_t p_t. With a constant body twist xi over the sweep, T_stamp_t = Exp(xi t)
/// (the model of Preprocess); with an externally propagated motion (e.g. IMU), T_stamp_t is
/// whatever the caller's function returns.

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "core/se3.hpp"

namespace fieldslam::frontends::lidar {

/// Points with their measurement time (same length).
struct TimedPoints {
  std::vector<Eigen::Vector3d> points;  ///< LiDAR frame at the measurement time, m.
  std::vector<double> time_s;           ///< Time after the scan stamp, s.
};

/// The sensor pose at stamp + t (s) relative to the pose at the stamp (T_stamp_t).
using SweepMotionFn = std::function<core::SE3(double t_s)>;

/// One point per voxel of edge `voxel_size_m` (m), the first in input order (as
/// VoxelDownsample), keeping its time; voxel_size_m <= 0 copies.
TimedPoints VoxelDownsampleTimed(const TimedPoints& in, double voxel_size_m);

/// Exp(xi t) p for each point (xi = (v, w): body twist, m/s and rad/s).
std::vector<Eigen::Vector3d> DeskewWithTwist(const TimedPoints& in, const core::Vector6d& xi);

/// motion(t) p for each point; `motion` is sampled at `knots` + 1 evenly spaced times over the
/// sweep and interpolated between them (core::Interpolate), so an IMU propagation is queried
/// a few tens of times per scan, not once per return.
std::vector<Eigen::Vector3d> DeskewWithMotion(const TimedPoints& in, const SweepMotionFn& motion,
                                              int knots = 32);

/// motion(duration_s k / knots), k = 0..knots: the samples DeskewWithMotion interpolates.
std::vector<core::SE3> MotionKnots(const SweepMotionFn& motion, double duration_s, int knots = 32);
/// Exp(xi t) as DeskewWithTwist applies it (m/s, rad/s), at t = start_s + (end_s - start_s)
/// k / knots, k = 0..knots (a twist extrapolates before the stamp too).
std::vector<core::SE3> TwistKnots(const core::Vector6d& xi, double start_s, double end_s,
                                  int knots = 32);

/// The latest measurement time of the points (0 for none), s.
double SweepDuration(const TimedPoints& in);

}  // namespace fieldslam::frontends::lidar
