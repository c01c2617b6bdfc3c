#pragma once
/// Measurements for the graph: what a frontend hands the backend. Frontends never see the
/// solver (DESIGN.md); they express what they measured with these value types, stamped with
/// the keyframe stamps the estimator told them (frontends/frontend.hpp), and the backend turns
/// each into a factor (backends/factor_builder.hpp).
///
/// Tangent conventions follow factors/parameter_layout.hpp: a pose difference is
/// [dt (m), dphi (rad)] with the rotation part in the body frame.

#include <Eigen/Core>
#include <string>

#include "core/preintegrated_imu.hpp"
#include "core/se3.hpp"
#include "core/time.hpp"

namespace fieldslam::core {

/// A measured motion between two keyframes: T_from_to = T_world_from^-1 T_world_to.
struct RelativePoseConstraint {
  Timestamp from_ns = 0;  ///< Stamp of the earlier keyframe, ns.
  Timestamp to_ns = 0;    ///< Stamp of the later keyframe, ns.
  SE3 T_from_to;          ///< The measured motion (body frames).
  /// Information of [dt (m, in `from`), dphi (rad)] of the motion, 6x6, symmetric PSD. Rows
  /// with zero information (degenerate directions) carry no constraint.
  Matrix6d information = Matrix6d::Identity();
  std::string source;  ///< Frontend name, for logs and timing ("lidar", "odometry", ...).
};

/// A measured position of a point on the body (a GNSS antenna) in a geo-frame that may differ
/// from the estimator's world frame by an unknown rigid alignment and time offset.
struct PositionConstraint {
  Timestamp stamp_ns = 0;  ///< Measurement stamp on the measuring clock, ns.
  Eigen::Vector3d p_geo = Eigen::Vector3d::Zero();           ///< Position in the geo-frame, m.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  ///< Of p_geo, m^2.
  Eigen::Vector3d p_body_antenna = Eigen::Vector3d::Zero();  ///< Lever arm in the body, m.
  std::string source = "gnss";                               ///< Frontend name.
};

/// A preintegrated IMU interval between two keyframes (its own stamps say which).
struct ImuConstraint {
  PreintegratedImu preintegrated;  ///< Deltas, bias Jacobians and covariance.
  std::string source = "imu";      ///< Frontend name.
};

}  // namespace fieldslam::core
