#include "sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"

namespace fieldslam::sim {

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

double StillStart(const SimOptions& options) {
  return std::min(options.trajectory.still_start_s, 0.25 * options.duration_s);
}

double RouteBudget(const SimOptions& options) {
  const double moving = options.duration_s - StillStart(options);
  const double ramp = std::min(3.0, 0.25 * moving);
  return options.trajectory.speed_mps * (moving - ramp);
}

std::vector<Eigen::Vector3d> LawnmowerRoute(double x0, double x1, double y0, double y1, double z,
                                            double lane_spacing_m, double budget_m) {
  std::vector<Eigen::Vector3d> pts;
  const double r = 0.5 * lane_spacing_m;
  double used = 0.0;
  int lane = 0;
  for (double y = y0; y <= y1 + 1e-9 && used < budget_m; y += lane_spacing_m, ++lane) {
    const bool forward = lane % 2 == 0;
    const double xa = forward ? x0 : x1, xb = forward ? x1 : x0;
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(xb - xa) / 0.5)));
    for (int k = 0; k <= n && used < budget_m; ++k) {
      const Eigen::Vector3d p(xa + (xb - xa) * k / n, y, z);
      if (!pts.empty()) used += (p - pts.back()).norm();
      pts.push_back(p);
    }
    if (y + lane_spacing_m > y1 + 1e-9) break;
    for (int k = 1; k < 12 && used < budget_m; ++k) {  // rounded turn to the next lane
      const double phi = M_PI * k / 12.0;
      const double dir = forward ? 1.0 : -1.0;
      const Eigen::Vector3d p(xb + dir * r * std::sin(phi), y + r - r * std::cos(phi), z);
      used += (p - pts.back()).norm();
      pts.push_back(p);
    }
  }
  return pts;
}

Scene BuildScene(const SimOptions& options, const core::LocalEnuFrame& enu) {
  if (options.world == "canal") return BuildCanalScene(options, enu);
  if (options.world == "forest") return BuildForestScene(options, enu);
  if (options.world == "field") return BuildFieldScene(options, enu);
  if (options.world == "far_field") return BuildFarFieldScene(options, enu);
  core::ErrorLocation loc;
  loc.key = "sim.world";
  throw core::Error(core::ErrorKind::kConfig, loc, "unknown world '" + options.world + "'");
}

}  // namespace fieldslam::sim
