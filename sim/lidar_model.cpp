#include "sim/lidar_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "core/units.hpp"
#include "sim/random.hpp"

namespace fieldslam::sim {

float Reflectivity(std::uint8_t cls) {
  switch (cls) {
    case kClassGround:
      return 0.35f;
    case kClassWater:
      return 0.05f;
    case kClassBank:
      return 0.45f;
    case kClassBush:
      return 0.6f;
    case kClassFloating:
      return 0.8f;
    case kClassTrunk:
      return 0.4f;
    case kClassCrown:
      return 0.55f;
    case kClassFuel:
      return 0.5f;
    case kClassCrop:
      return 0.7f;
    case kClassWeed:
      return 0.65f;
    case kClassCanalBed:
      return 0.3f;
    default:
      return 0.3f;
  }
}

LidarModel::LidarModel(const LidarOptions& options) : o_(options) {
  if (o_.max_elevation_deg < o_.min_elevation_deg || o_.max_range_m <= o_.min_range_m) {
    core::ErrorLocation loc;
    loc.key = "sim.lidar";
    throw core::Error(core::ErrorKind::kConfig, loc,
                      "need min_elevation_deg <= max_elevation_deg and min_range_m < max_range_m");
  }
  constexpr double kDeg = core::DegToRad(1.0);
  for (int r = 0; r < o_.rings; ++r) {
    const double f = o_.rings > 1 ? static_cast<double>(r) / (o_.rings - 1) : 0.5;
    elevations_.push_back(
        (o_.min_elevation_deg + f * (o_.max_elevation_deg - o_.min_elevation_deg)) * kDeg);
  }
  columns_ = std::max(1, static_cast<int>(std::lround(360.0 / o_.azimuth_step_deg)));
}

LidarSimScan LidarModel::Simulate(const World& world, const Trajectory& trajectory,
                                  const core::SE3& T_body_lidar, double t0_s,
                                  core::Timestamp stamp_ns, std::uint64_t seed) const {
  LidarSimScan scan;
  scan.stamp_ns = stamp_ns;
  Rng rng(seed);
  const double period = 1.0 / o_.rate_hz;
  const double cos_steep = std::cos(core::DegToRad(o_.water_steep_angle_deg));
  std::vector<double> cos_el(elevations_.size()), sin_el(elevations_.size());
  for (std::size_t r = 0; r < elevations_.size(); ++r) {
    cos_el[r] = std::cos(elevations_[r]);
    sin_el[r] = std::sin(elevations_[r]);
  }
  scan.points.reserve(static_cast<std::size_t>(columns_) * elevations_.size() / 2);
  for (int j = 0; j < columns_; ++j) {
    const double dt = period * j / columns_;
    const core::SE3 T_world_lidar = trajectory.Pose(t0_s + dt) * T_body_lidar;
    const Eigen::Matrix3d R = T_world_lidar.rotation.toRotationMatrix();
    const Eigen::Vector3d& origin = T_world_lidar.translation;
    const double az = 2.0 * M_PI * j / columns_;
    const double ca = std::cos(az), sa = std::sin(az);
    for (std::size_t r = 0; r < elevations_.size(); ++r) {
      const Eigen::Vector3d dir_l(cos_el[r] * ca, cos_el[r] * sa, sin_el[r]);
      const Eigen::Vector3d dir_w = R * dir_l;
      // Draw the per-ray numbers unconditionally: the stream does not depend on hits.
      const double noise = rng.Normal();
      const double u_keep = rng.Uniform();
      const double u_drop = rng.Uniform();
      Hit hit;
      if (!world.Raycast(origin, dir_w, o_.max_range_m, &hit)) continue;
      const double cos_inc = std::abs(dir_w.dot(hit.normal));
      if (hit.cls == kClassWater) {
        const bool steep = cos_inc >= cos_steep;
        ++scan.water_hits;
        if (steep) ++scan.steep_water_hits;
        const double p = steep ? o_.water_return_fraction : o_.water_oblique_return_fraction;
        if (u_keep >= p) continue;
        ++scan.water_returns;
        if (steep) ++scan.steep_water_returns;
      }
      if (u_drop < o_.dropout_probability) continue;
      const double range = hit.t + o_.range_noise_m * noise;
      if (range < o_.min_range_m || range > o_.max_range_m) continue;
      LidarSimPoint p;
      p.position = (dir_l * range).cast<float>();
      p.intensity = static_cast<float>(
          std::clamp(255.0 * Reflectivity(hit.cls) * (0.25 + 0.75 * cos_inc), 0.0, 255.0));
      p.ring = static_cast<std::uint16_t>(r);
      p.time_s = static_cast<float>(dt);
      p.cls = hit.cls;
      p.true_range = static_cast<float>(hit.t);
      scan.points.push_back(p);
    }
  }
  return scan;
}

std::string EncodePcdBinary(const std::vector<LidarSimPoint>& points) {
  const std::string n = std::to_string(points.size());
  std::string out =
      "# .PCD v0.7 - Point Cloud Data file format (fieldslam simulate)\nVERSION 0.7\n"
      "FIELDS x y z intensity ring t\nSIZE 4 4 4 4 2 4\nTYPE F F F F U F\nCOUNT 1 1 1 1 1 1\n"
      "WIDTH " +
      n + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA binary\n";
  constexpr std::size_t kStride = 22;
  const std::size_t header = out.size();
  out.resize(header + kStride * points.size());
  char* dst = out.data() + header;
  for (const auto& p : points) {  // x86 and ARM hosts are little-endian, as PCD expects
    std::memcpy(dst, p.position.data(), 12);
    std::memcpy(dst + 12, &p.intensity, 4);
    std::memcpy(dst + 16, &p.ring, 2);
    std::memcpy(dst + 18, &p.time_s, 4);
    dst += kStride;
  }
  return out;
}

}  // namespace fieldslam::sim
