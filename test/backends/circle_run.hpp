#pragma once
/// A synthetic drive on a circle for the estimator's loop tests: the truth, an odometry that
/// turns a little too much each step (a drift that leaves the loop open by itself), and the
/// feed of that odometry through the odometry frontend, one keyframe a second.

#include <cmath>
#include <vector>

#include "backends/estimator.hpp"
#include "core/measurements.hpp"

namespace fieldslam::test {

/// Keyframe k's stamp (one a second) and back.
inline core::Timestamp CircleStamp(int k) { return 1'000'000'000LL * (k + 1); }
inline int CircleIndex(core::Timestamp stamp) {
  return static_cast<int>(stamp / 1'000'000'000LL) - 1;
}

/// The pose of keyframe k on a circle of `radius_m` walked in `per_lap` keyframes, in the
/// estimator's world frame (the first keyframe at the origin: its gauge).
inline core::SE3 CircleTruth(int k, int per_lap, double radius_m) {
  const auto circle = [per_lap, radius_m](int i) {
    const double a = 2.0 * M_PI * i / per_lap;
    return core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ())),
                     Eigen::Vector3d(radius_m * std::cos(a), radius_m * std::sin(a), 0.0));
  };
  return circle(0).Inverse() * circle(k);
}

/// The truth's steps over `n` keyframes, each turned by `yaw_error_rad` more.
template <class Truth>
std::vector<core::SE3> DriftingOdometry(int n, const Truth& truth, double yaw_error_rad) {
  std::vector<core::SE3> out = {truth(0)};
  const core::SE3 turn(
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw_error_rad, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d::Zero());
  for (int k = 1; k < n; ++k) out.push_back(out.back() * truth(k - 1).Inverse() * truth(k) * turn);
  return out;
}

/// Feeds the odometry poses, keyframe k at CircleStamp(k).
inline void FeedOdometry(backends::Estimator& estimator, const std::vector<core::SE3>& odometry) {
  for (std::size_t k = 0; k < odometry.size(); ++k) {
    core::OdometryPose p;
    p.stamp_ns = CircleStamp(static_cast<int>(k));
    p.index = static_cast<std::int64_t>(k);
    p.t_odom_body = odometry[k].translation;
    const Eigen::Quaterniond& q = odometry[k].rotation;
    p.q_odom_body = Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
    estimator.Feed(core::Measurement(p));
  }
}

}  // namespace fieldslam::test
