#pragma once
/// Map export: a point map (e.g. frontends/lidar's LidarOdometry::MapPoints(), map frame, m)
/// written as a point-cloud file chosen by extension, through the io writers
/// (io/point_cloud_io.hpp). Coordinates are stored as float32 (PCD/PLY x y z), exact for the
/// LiDAR map, which holds float points in a local map frame; read back with ReadPointCloud.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace fieldslam::io {

/// Writes `points_map` (m) to `path`: .pcd (binary) or .ply (binary_little_endian), by extension
/// (case-insensitive), atomically (temp file + rename; parent folders are created). Throws
/// kInvalidArgument for another extension, kIo when the file cannot be written.
void WritePointMap(const std::string& path, const std::vector<Eigen::Vector3d>& points_map);

}  // namespace fieldslam::io
