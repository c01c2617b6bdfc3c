#include "mappers/terrain/direct_georeference.hpp"

#include <Eigen/Geometry>
#include <algorithm>

#include "core/error.hpp"

namespace fieldslam::mappers::terrain {

GeoreferencedPoints DirectGeoreference(const core::LidarScan& scan,
                                       const std::vector<StampedPose>& trajectory,
                                       const core::SE3& T_body_lidar) {
  if (trajectory.empty()) core::ThrowInvalidArgument("direct georeferencing: empty trajectory");
  for (std::size_t k = 1; k < trajectory.size(); ++k)
    if (trajectory[k].stamp_ns < trajectory[k - 1].stamp_ns)
      core::ThrowInvalidArgument("direct georeferencing: the trajectory is not sorted by time");
  const Eigen::Matrix3d R_lu = T_body_lidar.rotation.toRotationMatrix();
  const Eigen::Vector3d& r_lu = T_body_lidar.translation;
  GeoreferencedPoints out;
  out.points.reserve(scan.points.size());
  const auto before = [](const StampedPose& p, core::Timestamp t) { return p.stamp_ns < t; };
  for (const core::LidarPoint& p : scan.points) {
    const core::Timestamp t = scan.stamp_ns + p.time_offset_ns;
    const auto it = std::lower_bound(trajectory.begin(), trajectory.end(), t, before);
    if (t < trajectory.front().stamp_ns || it == trajectory.end()) {
      ++out.outside_trajectory;
      continue;
    }
    core::SE3 T_world_body = it->T_world_body;
    if (it->stamp_ns != t) {
      const StampedPose& a = *(it - 1);
      const double s =
          static_cast<double>(t - a.stamp_ns) / static_cast<double>(it->stamp_ns - a.stamp_ns);
      T_world_body =
          core::SE3(a.T_world_body.rotation.slerp(s, it->T_world_body.rotation),
                    (1 - s) * a.T_world_body.translation + s * it->T_world_body.translation);
    }
    const Eigen::Matrix3d R_b = T_world_body.rotation.toRotationMatrix();
    const Eigen::Vector3d r_l = p.position.cast<double>();
    out.points.push_back(T_world_body.translation + R_b * r_lu + R_b * R_lu * r_l);  // eq. 1
  }
  return out;
}

std::vector<Eigen::Vector3d> ToUtmPoints(const std::vector<Eigen::Vector3d>& enu,
                                         const core::Geodetic& origin, core::UtmPosition* zone) {
  const core::LocalEnuFrame frame(origin);
  const core::UtmPosition o = core::ToUtm(origin);
  if (zone != nullptr) *zone = o;
  std::vector<Eigen::Vector3d> out;
  out.reserve(enu.size());
  for (const Eigen::Vector3d& p : enu) {
    core::UtmPosition u = core::ToUtm(frame.ToGeodetic(p));
    out.emplace_back(u.easting_m, u.northing_m, u.altitude_m);
  }
  return out;
}

}  // namespace fieldslam::mappers::terrain
