#pragma once
/// State types: a navigation state of the window and a stamped pose of a trajectory.

#include <Eigen/Core>
#include <vector>

#include "core/se3.hpp"
#include "core/time.hpp"

namespace fieldslam::core {

/// A keyframe's state in the sliding window.
struct NavState {
  Timestamp stamp_ns = 0;                                ///< Time of the state, ns.
  SE3 T_world_body;                                      ///< Pose of the body in the world (ENU).
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();     ///< Body velocity in the world, m/s.
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   ///< b_g, rad/s.
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  ///< b_a, m/s^2.
};

/// One pose of a trajectory at a time stamp.
struct StampedPose {
  Timestamp stamp_ns = 0;  ///< Time of the pose, ns.
  SE3 T_world_body;        ///< Pose in the trajectory's world frame.
};

/// A trajectory: poses in the order they were read or estimated (usually increasing time).
using Trajectory = std::vector<StampedPose>;

}  // namespace fieldslam::core
