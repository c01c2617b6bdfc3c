#include "frontends/lidar/preprocessor.hpp"

#include <cmath>

namespace fieldslam::frontends::lidar {

PreprocessedScan Preprocess(const core::LidarScan& scan, const PreprocessOptions& options,
                            const std::optional<core::Vector6d>& twist) {
  PreprocessedScan out;
  out.num_input = scan.points.size();
  out.points.reserve(scan.points.size());
  if (scan.has_point_time) out.time_s.reserve(scan.points.size());
  const bool deskew = options.deskew && scan.has_point_time && twist.has_value() &&
                      twist->allFinite() && twist->norm() > 0.0;
  out.deskewed = deskew;
  const double min2 = options.min_range_m * options.min_range_m;
  const double max2 = options.max_range_m * options.max_range_m;
  const core::Vector6d xi = deskew ? *twist : core::Vector6d::Zero();
  for (const core::LidarPoint& lp : scan.points) {
    const Eigen::Vector3d p = lp.position.cast<double>();
    if (!p.allFinite()) {
      ++out.num_non_finite;
      continue;
    }
    const double r2 = p.squaredNorm();
    if (r2 < min2 || r2 > max2) {
      ++out.num_out_of_range;
      continue;
    }
    if (scan.has_point_time) out.time_s.push_back(static_cast<double>(lp.time_offset_ns) * 1e-9);
    if (deskew && lp.time_offset_ns != 0) {
      const double t = static_cast<double>(lp.time_offset_ns) * 1e-9;
      // Exp(xi t) p: rotation exact, translation J_l(phi) v t to second order in phi.
      const Eigen::Vector3d phi = xi.tail<3>() * t;
      const Eigen::Vector3d v = xi.head<3>() * t;
      out.points.push_back(core::ExpSO3(phi) * p + v + 0.5 * phi.cross(v));
    } else {
      out.points.push_back(p);
    }
  }
  return out;
}

}  // namespace fieldslam::frontends::lidar
