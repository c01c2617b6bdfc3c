#pragma once
/// Direct georeferencing of LiDAR returns, the DSM paper's eq. 1:
///   r = r_b(t) + R_b(t) r_lu + R_b(t) R_lu r_l(t)
/// with r_l(t) the return in the LiDAR frame at its firing time t, r_lu the lever arm (LiDAR
/// origin in the body frame, m), R_lu the boresight (LiDAR axes to body axes), and r_b(t),
/// R_b(t) the body pose from the trajectory at t (linear in position, slerp in rotation between
/// the two poses around t). T_body_lidar = (R_lu, r_lu) in fieldslam's naming. The mapped
/// points are in the trajectory's frame (world / ENU); ToUtmPoints takes ENU points to UTM.

#include <Eigen/Core>
#include <vector>

#include "core/geodesy.hpp"
#include "core/measurements.hpp"
#include "core/se3.hpp"

namespace fieldslam::mappers::terrain {

/// One pose of the trajectory.
struct StampedPose {
  core::Timestamp stamp_ns = 0;  ///< Time, ns.
  core::SE3 T_world_body;        ///< Body pose in the world (ENU) frame.
};

/// What DirectGeoreference placed.
struct GeoreferencedPoints {
  std::vector<Eigen::Vector3d> points;  ///< World (ENU) positions, m.
  std::size_t outside_trajectory = 0;   ///< Returns fired outside the trajectory's span.
};

/// Places each return of `scan` at its firing time (stamp_ns + time_offset_ns) by eq. 1.
/// `trajectory` is sorted by time (throws kInvalidArgument otherwise or when empty).
GeoreferencedPoints DirectGeoreference(const core::LidarScan& scan,
                                       const std::vector<StampedPose>& trajectory,
                                       const core::SE3& T_body_lidar);

/// UTM easting, northing, height (m) of ENU points of the frame anchored at `origin`.
std::vector<Eigen::Vector3d> ToUtmPoints(const std::vector<Eigen::Vector3d>& enu,
                                         const core::Geodetic& origin, core::UtmPosition* zone);

}  // namespace fieldslam::mappers::terrain
