#include "sim/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace fieldslam::sim {

namespace {
constexpr int kDegree = 5;

template <class T>
T Zero() {
  if constexpr (std::is_same_v<T, double>) {
    return 0.0;
  } else {
    return T::Zero();
  }
}
}  // namespace

template <class T>
QuinticBSpline<T>::QuinticBSpline(std::vector<T> control, double knot_interval_s)
    : h_(knot_interval_s) {
  if (control.size() < kDegree + 1 || !(knot_interval_s > 0.0)) {
    core::ThrowInvalidArgument("QuinticBSpline needs >= 6 control values and a positive interval");
  }
  duration_ = static_cast<double>(control.size() - kDegree) * h_;
  levels_.push_back(std::move(control));
  for (int k = 1; k <= 4; ++k) {
    const auto& prev = levels_.back();
    std::vector<T> next(prev.size() - 1);
    for (std::size_t i = 0; i + 1 < prev.size(); ++i) next[i] = (prev[i + 1] - prev[i]) / h_;
    levels_.push_back(std::move(next));
  }
}

template <class T>
T QuinticBSpline<T>::Evaluate(double t, int order) const {
  if (levels_.empty() || order < 0 || order > 4) return Zero<T>();
  t = std::clamp(t, 0.0, duration_);
  const int p = kDegree - order;
  const auto n_segments = static_cast<int>(levels_[0].size()) - kDegree;
  int i = std::min(static_cast<int>(std::floor(t / h_)), n_segments - 1);
  const double u = t / h_ - i;
  // Segment i of the derivative spline of order k uses values i .. i + kDegree - k of level k.
  const auto& c = levels_[static_cast<std::size_t>(order)];
  T d[kDegree + 1];
  for (int j = 0; j <= p; ++j) d[j] = c[static_cast<std::size_t>(i + j)];
  for (int r = 1; r <= p; ++r) {
    for (int j = p; j >= r; --j) {
      const double alpha = (u + p - j) / static_cast<double>(p + 1 - r);
      d[j] = (1.0 - alpha) * d[j - 1] + alpha * d[j];
    }
  }
  return d[p];
}

template class QuinticBSpline<double>;
template class QuinticBSpline<Eigen::Vector3d>;

std::vector<Eigen::Vector3d> ResamplePolyline(const std::vector<Eigen::Vector3d>& points,
                                              double step_m) {
  std::vector<Eigen::Vector3d> out;
  if (points.empty()) return out;
  out.push_back(points.front());
  double carry = 0.0;  // arc length since the last output point
  for (std::size_t i = 1; i < points.size(); ++i) {
    const Eigen::Vector3d seg = points[i] - points[i - 1];
    const double len = seg.norm();
    double s = step_m - carry;
    while (s <= len) {
      out.push_back(points[i - 1] + seg * (s / len));
      s += step_m;
    }
    carry = len - (s - step_m);
  }
  if ((out.back() - points.back()).norm() > 1e-9) out.push_back(points.back());
  return out;
}

namespace {
/// Smooth progress 0..1 with constant speed between ramps of fraction r at each end.
double Progress(double x, double r) {
  x = std::clamp(x, 0.0, 1.0);
  if (r <= 0.0) return x;
  // Velocity profile: smoothstep up over [0, r], 1, smoothstep down over [1 - r, 1].
  // Integral of smoothstep 3u^2 - 2u^3 over [0, u] = u^3 - u^4 / 2.
  const double total = 1.0 - r;  // area under the profile
  auto ramp_area = [r](double u) { return r * (u * u * u - 0.5 * u * u * u * u); };
  double area = 0.0;
  if (x < r) {
    area = ramp_area(x / r);
  } else if (x <= 1.0 - r) {
    area = ramp_area(1.0) + (x - r);
  } else {
    const double u = (1.0 - x) / r;
    area = total - ramp_area(u);
  }
  return area / total;
}
}  // namespace

Trajectory::Trajectory(const Route& route, const TrajectoryTiming& timing)
    : attitude_(route.attitude),
      gravity_(timing.gravity_mps2),
      still_s_(timing.still_s),
      yaw_swing_rad_(timing.yaw_swing_rad),
      yaw_swing_period_s_(timing.yaw_swing_period_s) {
  const double duration_s = timing.duration_s;
  const double knot_interval_s = timing.knot_interval_s;
  const double ramp_s = timing.ramp_s;
  const double still_s = timing.still_s;
  if (route.points.empty() || !(duration_s > 0.0) || !(still_s >= 0.0) ||
      !(timing.yaw_swing_period_s > 0.0)) {
    core::ThrowInvalidArgument(
        "Trajectory needs a route, a positive duration and swing period and a non-negative "
        "still start");
  }
  const int intervals = std::max(1, static_cast<int>(std::lround(duration_s / knot_interval_s)));
  // With a still start the spline gets kDegree copies of its first control value in front, so
  // that it is exactly at rest (every derivative zero) until spline time 3h and leaves rest
  // smoothly (C4); without them it starts at about 0.2 m/s. The motion then spans the progress
  // profile's intervals plus 2h of that smooth start: h is chosen so that it is duration_s.
  const int pad = still_s > 0.0 ? kDegree : 0;
  const double h = duration_s / (intervals + (pad > 0 ? 2 : 0));
  rest_s_ = pad > 0 ? 3.0 * h : 0.0;
  const double profile_s = intervals * h;
  // Cumulative arc length of the route.
  std::vector<double> arc(route.points.size(), 0.0);
  for (std::size_t i = 1; i < arc.size(); ++i) {
    arc[i] = arc[i - 1] + (route.points[i] - route.points[i - 1]).norm();
  }
  const double length = arc.back();
  auto at_arc = [&](double s, Eigen::Vector3d* tangent) {
    s = std::clamp(s, 0.0, length);
    auto it = std::upper_bound(arc.begin(), arc.end(), s);
    std::size_t j = it == arc.end() ? arc.size() - 1 : static_cast<std::size_t>(it - arc.begin());
    j = std::max<std::size_t>(j, 1);
    if (j >= arc.size()) j = arc.size() - 1;
    if (arc.size() == 1) {
      *tangent = Eigen::Vector3d::UnitX();
      return route.points[0];
    }
    const double seg = arc[j] - arc[j - 1];
    const double f = seg > 0 ? (s - arc[j - 1]) / seg : 0.0;
    *tangent = (route.points[j] - route.points[j - 1]).normalized();
    return Eigen::Vector3d(route.points[j - 1] + f * (route.points[j] - route.points[j - 1]));
  };
  // Control value k of a uniform quintic spline is centred on time (k - 2) h; the progress
  // profile is flat at both ends, so the spline starts and ends (nearly) at rest.
  const int n = intervals + kDegree;
  const double ramp_fraction = std::clamp(ramp_s / profile_s, 0.0, 0.45);
  std::vector<Eigen::Vector3d> pos(static_cast<std::size_t>(n));
  std::vector<double> yaw(static_cast<std::size_t>(n));
  double prev_yaw = 0.0;
  for (int k = 0; k < n; ++k) {
    const double tc = (k - 2) * h;
    const double s = length * Progress(tc / profile_s, ramp_fraction);
    Eigen::Vector3d tangent;
    pos[static_cast<std::size_t>(k)] = at_arc(s, &tangent);
    // Heading looks ahead a little so that it is defined at the ends and turns smoothly.
    Eigen::Vector3d ahead_t;
    const Eigen::Vector3d ahead = at_arc(std::min(s + 2.0, length), &ahead_t);
    const Eigen::Vector3d back = at_arc(std::max(s - 2.0, 0.0), &ahead_t);
    Eigen::Vector3d dir = ahead - back;
    double y = std::atan2(dir.y(), dir.x());
    if (dir.head<2>().norm() < 1e-6) y = prev_yaw;
    if (route.fixed_yaw) y = route.yaw_rad;
    if (k > 0) {  // unwrap
      while (y - prev_yaw > M_PI) y -= 2.0 * M_PI;
      while (y - prev_yaw < -M_PI) y += 2.0 * M_PI;
    }
    yaw[static_cast<std::size_t>(k)] = y;
    prev_yaw = y;
  }
  pos.insert(pos.begin(), static_cast<std::size_t>(pad), pos.front());
  yaw.insert(yaw.begin(), static_cast<std::size_t>(pad), yaw.front());
  position_ = QuinticBSpline<Eigen::Vector3d>(std::move(pos), h);
  yaw_ = QuinticBSpline<double>(std::move(yaw), h);
}

Eigen::Quaterniond Trajectory::Attitude(double t) const {
  // The swing starts from zero rate and zero offset, so the attitude stays smooth at take-off.
  const double moving_s = std::max(0.0, t - rest_s_);
  const double psi =
      yaw_.Evaluate(t) +
      0.5 * yaw_swing_rad_ * (1.0 - std::cos(2.0 * M_PI * moving_s / yaw_swing_period_s_));
  if (attitude_ == AttitudeMode::kLevel) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()));
  }
  Eigen::Vector3d thrust = position_.Evaluate(t, 2) + Eigen::Vector3d(0.0, 0.0, gravity_);
  if (thrust.norm() < 1e-6) thrust = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d b3 = thrust.normalized();
  const Eigen::Vector3d xc(std::cos(psi), std::sin(psi), 0.0);
  const Eigen::Vector3d b2 = b3.cross(xc).normalized();
  const Eigen::Vector3d b1 = b2.cross(b3);
  Eigen::Matrix3d R;
  R.col(0) = b1;
  R.col(1) = b2;
  R.col(2) = b3;
  return Eigen::Quaterniond(R).normalized();
}

core::SE3 Trajectory::Pose(double t) const {
  t = MotionTime(t);
  return core::SE3(Attitude(t), position_.Evaluate(t));
}

MotionState Trajectory::Evaluate(double t) const {
  MotionState s;
  if (t < still_s_) {  // resting at the start: every derivative zero
    s.T_world_body = Pose(t);
    return s;
  }
  t = MotionTime(t);
  s.T_world_body = core::SE3(Attitude(t), position_.Evaluate(t));
  s.v_world = position_.Evaluate(t, 1);
  s.a_world = position_.Evaluate(t, 2);
  // Angular rate from a central difference of the analytic attitude: the attitude is C2 in t,
  // so the O(dt^2) error (~1e-10 rad/s) is far below any sensor noise.
  constexpr double kDt = 1e-4;
  const double t0 = std::clamp(t - kDt, 0.0, position_.duration());
  const double t1 = std::clamp(t + kDt, 0.0, position_.duration());
  if (t1 > t0) {
    const Eigen::Quaterniond q0 = Attitude(t0), q1 = Attitude(t1);
    s.omega_body = core::LogSO3(q0.conjugate() * q1) / (t1 - t0);
  }
  return s;
}

}  // namespace fieldslam::sim
