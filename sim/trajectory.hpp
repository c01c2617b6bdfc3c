#pragma once
/// The platform's motion: a smooth path through time with exact derivatives.
///
/// Position and yaw are uniform quintic B-splines (C4: continuous acceleration, jerk and
/// snap), so the IMU signals derived from them are continuous. A multirotor's attitude follows
/// its thrust: the body z axis is parallel to a + g (differential flatness, Mellinger & Kumar
/// 2011) with the yaw of the spline; a gantry keeps a level attitude with the spline's yaw.

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "core/se3.hpp"

namespace fieldslam::sim {

/// A uniform B-spline of degree 5 over control values, knot spacing h, defined on
/// [0, (n - 5) h] for n control values.
template <class T>
class QuinticBSpline {
 public:
  QuinticBSpline() = default;
  /// Control values and knot spacing (s); needs at least 6 values.
  QuinticBSpline(std::vector<T> control, double knot_interval_s);
  /// The value (order 0) or a time derivative (order 1..4) at t, s; t is clamped to the span.
  T Evaluate(double t, int order = 0) const;
  /// End of the span, s.
  double duration() const { return duration_; }

 private:
  std::vector<std::vector<T>> levels_;  // control values of the derivative splines, level = order
  double h_ = 1.0;
  double duration_ = 0.0;
};

/// One state of the trajectory, body = IMU frame.
struct MotionState {
  core::SE3 T_world_body;                                ///< Pose in the ENU world.
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();     ///< Velocity, m/s.
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();     ///< Acceleration, m/s^2.
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();  ///< Angular rate in body, rad/s.
};

/// How the attitude is derived from the path.
enum class AttitudeMode {
  kMultirotor,  ///< Body z along the thrust direction a + g, heading from the yaw spline.
  kLevel,       ///< Body z up, heading from the yaw spline (gantry, ground platform).
};

/// A route (polyline in the world) the trajectory follows.
struct Route {
  std::vector<Eigen::Vector3d> points;                ///< Polyline vertices, m (ENU).
  AttitudeMode attitude = AttitudeMode::kMultirotor;  ///< How attitude is derived.
  bool fixed_yaw = false;  ///< Keep `yaw_rad` instead of facing along the route.
  double yaw_rad = 0.0;    ///< Heading when fixed_yaw, rad (0 = east).
};

/// How a Trajectory flies its route in time.
struct TrajectoryTiming {
  /// Seconds of motion: the whole route is flown once in this time (faster or slower than
  /// planned when the route length does not match).
  double duration_s = 60.0;
  double knot_interval_s = 1.0;  ///< Spline knot spacing, s.
  double ramp_s = 3.0;           ///< Speeding up at the start and slowing down at the end, s.
  double gravity_mps2 = 9.81;    ///< Gravity for the multirotor attitude, m/s^2.
  /// With still_s > 0 the platform first rests at the route's start for that long (the
  /// pre-flight still period every real flight has); duration() is then still_s + duration_s.
  double still_s = 0.0;
  /// Heading swing on top of the route's heading: the yaw leaves it by up to
  /// yaw_swing_rad (1 - cos(2 pi t / yaw_swing_period_s)) / 2 over the motion (t from the start
  /// of motion), a peak rate of pi yaw_swing_rad / yaw_swing_period_s. 0: none.
  double yaw_swing_rad = 0.0;
  double yaw_swing_period_s = 4.0;  ///< Period of the swing, s.
};

/// The trajectory of the run: starts and ends at rest, speeds ramp smoothly.
class Trajectory {
 public:
  /// Follows `route` with `timing`.
  Trajectory(const Route& route, const TrajectoryTiming& timing);
  /// The state at time t (s from the start; clamped to [0, duration]).
  MotionState Evaluate(double t) const;
  /// The pose only (cheaper than Evaluate).
  core::SE3 Pose(double t) const;
  /// Length of the run, s.
  double duration() const { return still_s_ + position_.duration() - rest_s_; }

 private:
  /// Time on the spline for run time t: rest_s_ (the spline is at rest up to it) during the
  /// still start.
  double MotionTime(double t) const { return rest_s_ + std::max(0.0, t - still_s_); }
  Eigen::Quaterniond Attitude(double t) const;
  QuinticBSpline<Eigen::Vector3d> position_;
  QuinticBSpline<double> yaw_;
  AttitudeMode attitude_;
  double gravity_;
  double still_s_ = 0.0;
  double rest_s_ = 0.0;  // spline time where the motion leaves rest (0 without a still start)
  double yaw_swing_rad_ = 0.0;
  double yaw_swing_period_s_ = 4.0;
};

/// A polyline resampled at `step_m` spacing (the last vertex kept), m.
std::vector<Eigen::Vector3d> ResamplePolyline(const std::vector<Eigen::Vector3d>& points,
                                              double step_m);

}  // namespace fieldslam::sim
