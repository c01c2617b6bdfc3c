#pragma once
/// Test helpers of the LiDAR frontend: readers of the two small pose files of the shared
/// registration pairs (the point clouds themselves are read with io/: ReadPointCloud,
/// ReadXyzText, OpenDataset), a ray-cast synthetic scene (ground, walls, poles, boxes) and pose
/// error measures.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/measurements.hpp"
#include "core/se3.hpp"

namespace fieldslam::frontends::lidar::testing {

/// libpointmatcher's carCloudList.csv: file name -> 4x4 pose.
inline std::map<std::string, Eigen::Matrix4d> ReadPoseList(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::map<std::string, Eigen::Matrix4d> poses;
  while (std::getline(in, line)) {
    const std::size_t comma = line.find(',');
    if (comma == std::string::npos) continue;
    std::string rest = line.substr(comma + 1);
    std::replace(rest.begin(), rest.end(), ',', ' ');
    std::istringstream s(rest);
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) s >> T(r, c);
    }
    poses[line.substr(0, comma)] = T;
  }
  return poses;
}

/// A whitespace-separated 4x4 matrix.
inline Eigen::Matrix4d ReadMatrix4(const std::string& path) {
  std::ifstream in(path);
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) in >> T(r, c);
  }
  return T;
}

/// A scan of the given points (no per-point time).
inline core::LidarScan MakeScan(const std::vector<Eigen::Vector3d>& points,
                                core::Timestamp stamp_ns = 0) {
  core::LidarScan scan;
  scan.stamp_ns = stamp_ns;
  for (const auto& p : points) {
    core::LidarPoint lp;
    lp.position = p.cast<float>();
    scan.points.push_back(lp);
  }
  return scan;
}

/// A sensor pose 1.8 m above the ground at (x, y) with a yaw in degrees.
inline core::SE3 Pose(double x, double y, double yaw_deg) {
  return core::SE3(
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(x, y, 1.8));
}

/// Translation error |t of a^-1 b|, m.
inline double TranslationError(const core::SE3& a, const core::SE3& b) {
  return (a.Inverse() * b).translation.norm();
}
/// Rotation error angle of a^-1 b, degrees.
inline double RotationErrorDeg(const core::SE3& a, const core::SE3& b) {
  return core::AngleOf((a.Inverse() * b).rotation) * 180.0 / M_PI;
}

/// A structured synthetic world for ray casting: ground z = 0, vertical walls, poles, boxes.
struct Scene {
  struct Wall {  // Vertical plane a x + b y = c between z 0 and height, within a segment.
    Eigen::Vector2d from, to;
    double height;
  };
  struct Pole {
    Eigen::Vector2d center;
    double radius, height;
  };
  struct Box {
    Eigen::Vector3d lo, hi;
  };
  bool ground = true;
  std::vector<Wall> walls;
  std::vector<Pole> poles;
  std::vector<Box> boxes;

  /// Distance along unit `d` from `o` to the first surface, or < 0 when nothing is hit.
  double Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range) const {
    double best = max_range;
    bool hit = false;
    auto take = [&](double t) {
      if (t > 1e-6 && t < best) {
        best = t;
        hit = true;
      }
    };
    if (ground && d.z() < -1e-9) take(-o.z() / d.z());
    for (const Wall& w : walls) {
      const Eigen::Vector2d e = w.to - w.from;
      const Eigen::Vector2d n(-e.y(), e.x());
      const double denom = n.dot(d.head<2>());
      if (std::abs(denom) < 1e-12) continue;
      const double t = n.dot(w.from - o.head<2>()) / denom;
      const Eigen::Vector3d p = o + t * d;
      const double s = (p.head<2>() - w.from).dot(e) / e.squaredNorm();
      if (s >= 0 && s <= 1 && p.z() >= 0 && p.z() <= w.height) take(t);
    }
    for (const Pole& pole : poles) {
      const Eigen::Vector2d oc = o.head<2>() - pole.center;
      const double a = d.head<2>().squaredNorm();
      const double b = 2 * oc.dot(d.head<2>());
      const double c = oc.squaredNorm() - pole.radius * pole.radius;
      const double disc = b * b - 4 * a * c;
      if (a < 1e-12 || disc < 0) continue;
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      const double z = o.z() + t * d.z();
      if (z >= 0 && z <= pole.height) take(t);
    }
    for (const Box& box : boxes) {
      double t0 = 0, t1 = max_range;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) {
          if (o[a] < box.lo[a] || o[a] > box.hi[a]) t0 = t1 + 1;
          continue;
        }
        double ta = (box.lo[a] - o[a]) / d[a], tb = (box.hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (t0 <= t1) take(t0);
    }
    return hit ? best : -1.0;
  }
};

/// A courtyard 50 m x 40 m: ground, four walls of different heights, an inner wall, poles
/// and boxes placed without symmetry.
inline Scene Courtyard() {
  Scene s;
  s.walls = {{{-20, -15}, {30, -15}, 6.0},
             {{30, -15}, {30, 25}, 8.0},
             {{30, 25}, {-20, 25}, 5.0},
             {{-20, 25}, {-20, -15}, 7.0},
             {{5, 8}, {14, 12}, 3.0}};
  const double poles[][2] = {{3, -4}, {-6, 5},  {11, -9},  {-12, -7}, {18, 3},
                             {7, 17}, {-3, 14}, {22, -11}, {-15, 18}, {1, 6}};
  for (const auto& p : poles) s.poles.push_back({{p[0], p[1]}, 0.25, 4.0});
  s.boxes = {{{-8, -12, 0}, {-5, -10, 2}},
             {{15, 15, 0}, {19, 17, 3}},
             {{-16, 0, 0}, {-14, 4, 1.5}},
             {{8, -2, 0}, {9, 1, 2.5}}};
  return s;
}

/// A straight corridor along x: ground and two long walls at y = +-3 (degenerate along x).
inline Scene Corridor() {
  Scene s;
  s.walls = {{{-500, -3}, {500, -3}, 4.0}, {{-500, 3}, {500, 3}, 4.0}};
  return s;
}

/// Sensor sampling of SimulateScan.
struct SensorModel {
  int rings = 64;       ///< Beams, evenly from min to max elevation.
  int azimuths = 1024;  ///< Firings per turn.
  double min_elevation_deg = -25.0;
  double max_elevation_deg = 15.0;
  double max_range = 80.0;  ///< m.
  double sweep_s = 0.1;     ///< Sweep duration, s (time of the last firing).
};

/// A scan of `scene` by a sensor at pose T_world_at(t) at stamp + t (any motion, e.g. an
/// accelerating one); the points carry their time.
inline core::LidarScan SimulateScanAlong(const Scene& scene,
                                         const std::function<core::SE3(double)>& T_world_at,
                                         const SensorModel& model, core::Timestamp stamp_ns) {
  core::LidarScan scan;
  scan.stamp_ns = stamp_ns;
  scan.has_point_time = true;
  scan.has_ring = true;
  for (int a = 0; a < model.azimuths; ++a) {
    const double t = model.sweep_s * a / model.azimuths;
    const core::SE3 pose = T_world_at(t);
    const double az = 2 * M_PI * a / model.azimuths;
    for (int r = 0; r < model.rings; ++r) {
      const double el =
          (model.min_elevation_deg +
           (model.max_elevation_deg - model.min_elevation_deg) * r / std::max(1, model.rings - 1)) *
          M_PI / 180;
      const Eigen::Vector3d d_sensor(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                     std::sin(el));
      const double range = scene.Cast(pose.translation, pose.rotation * d_sensor, model.max_range);
      if (range <= 0) continue;
      core::LidarPoint p;
      p.position = (range * d_sensor).cast<float>();
      p.ring = static_cast<std::uint16_t>(r);
      p.time_offset_ns = static_cast<std::int32_t>(std::llround(t * 1e9));
      scan.points.push_back(p);
    }
  }
  return scan;
}

/// A scan of `scene` from T_world_sensor at the stamp; with `twist` (body, m/s and rad/s) the
/// sensor moves during the sweep (pose at t: T * Exp(twist t)) and points carry their time.
inline core::LidarScan SimulateScan(const Scene& scene, const core::SE3& T_world_sensor,
                                    const SensorModel& model, core::Timestamp stamp_ns,
                                    const core::Vector6d* twist = nullptr) {
  core::LidarScan scan = SimulateScanAlong(
      scene,
      [&](double t) {
        return twist != nullptr ? T_world_sensor * core::ExpSE3(*twist * t) : T_world_sensor;
      },
      model, stamp_ns);
  scan.has_point_time = twist != nullptr;
  return scan;
}

/// Points of a scan as doubles.
inline std::vector<Eigen::Vector3d> Positions(const core::LidarScan& scan) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : scan.points) out.push_back(p.position.cast<double>());
  return out;
}

}  // namespace fieldslam::frontends::lidar::testing
