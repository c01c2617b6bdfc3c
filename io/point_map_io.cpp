#include "io/point_map_io.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/error.hpp"
#include "core/measurements.hpp"
#include "io/pcd_io.hpp"
#include "io/ply_io.hpp"

namespace fieldslam::io {

void WritePointMap(const std::string& path, const std::vector<Eigen::Vector3d>& points_map) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".pcd" && ext != ".ply") {
    core::ThrowInvalidArgument("map export to " + path + ": unknown extension '" + ext +
                               "' (expected .pcd or .ply)");
  }
  core::LidarScan cloud;
  cloud.source = path;
  cloud.points.resize(points_map.size());
  for (std::size_t i = 0; i < points_map.size(); ++i) {
    cloud.points[i].position = points_map[i].cast<float>();
  }
  if (ext == ".pcd") {
    WritePcd(path, cloud, PcdEncoding::kBinary);
  } else {
    WritePly(path, cloud, PlyEncoding::kBinaryLittleEndian);
  }
}

}  // namespace fieldslam::io
