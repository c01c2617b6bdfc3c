#include "io/kitti_bin_io.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "io/file_bytes.hpp"
#include "io/pcd_io.hpp"
#include "io/ply_io.hpp"

namespace fieldslam::io {

namespace {

// Decodes packed float32 x, y, z, reflectance straight into the scan: one pass, one allocation.
PointCloudReadResult DecodeKittiBin(const char* data, std::size_t size, const std::string& name,
                                    const PointCloudReadOptions& options) {
  constexpr std::size_t kPointBytes = 16;
  if (size % kPointBytes != 0) {
    const std::size_t complete = size / kPointBytes;
    core::ThrowInputAtByte(name, static_cast<std::int64_t>(complete * kPointBytes),
                           "truncated KITTI scan: " + std::to_string(size) +
                               " bytes is not a multiple of 16 (float32 x y z reflectance); " +
                               "the last point is incomplete");
  }
  const std::size_t n = size / kPointBytes;
  PointCloudReadResult result;
  result.points_in_file = n;
  result.scan.source = name;
  result.scan.points.resize(n);
  std::size_t kept = 0;
  float v[4];
  for (std::size_t i = 0; i < n; ++i) {
    std::memcpy(v, data + i * kPointBytes, kPointBytes);
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) continue;
    core::LidarPoint& p = result.scan.points[kept++];
    p.position = Eigen::Vector3f(v[0], v[1], v[2]);
    p.intensity = std::isfinite(v[3]) ? v[3] : 0.0f;
  }
  result.scan.points.resize(kept);
  result.dropped_non_finite = n - kept;
  if (result.dropped_non_finite > 0 && options.logger) {
    options.logger->Warn(name + ": dropped " + std::to_string(result.dropped_non_finite) + " of " +
                         std::to_string(n) + " points with NaN/inf coordinates or time");
  }
  result.fields = {"x", "y", "z", "reflectance"};
  result.encoding = "kitti_bin";
  return result;
}

}  // namespace

PointCloudReadResult ParseKittiBin(const std::string& bytes, const std::string& name,
                                   const PointCloudReadOptions& options) {
  return DecodeKittiBin(bytes.data(), bytes.size(), name, options);
}

PointCloudReadResult ReadKittiBin(const std::string& path, const PointCloudReadOptions& options) {
  thread_local std::vector<char> buffer;
  ReadFileInto(path, buffer);
  if (buffer.empty() && options.logger) {
    options.logger->Warn(path + ": empty scan file (0 bytes, no points)");
  }
  return DecodeKittiBin(buffer.data(), buffer.size(), path, options);
}

std::string EncodeKittiBin(const core::LidarScan& scan) {
  std::string out(scan.points.size() * 16, '\0');
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const auto& p = scan.points[i];
    const float v[4] = {p.position.x(), p.position.y(), p.position.z(), p.intensity};
    std::memcpy(out.data() + i * 16, v, 16);
  }
  return out;
}

void WriteKittiBin(const std::string& path, const core::LidarScan& scan) {
  core::WriteFileAtomically(path, EncodeKittiBin(scan));
}

// The by-extension entry points of io/point_cloud_io.hpp.

namespace {
std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}
}  // namespace

PointCloudReadResult ReadPointCloud(const std::string& path, const PointCloudReadOptions& options) {
  const std::string ext = LowerExtension(path);
  if (ext == ".pcd") return ReadPcd(path, options);
  if (ext == ".ply") return ReadPly(path, options);
  if (ext == ".bin") return ReadKittiBin(path, options);
  core::ThrowInvalidArgument("unknown point cloud extension '" + ext + "' of " + path +
                             " (expected .pcd, .ply or .bin)");
}

void WritePointCloud(const std::string& path, const core::LidarScan& scan) {
  const std::string ext = LowerExtension(path);
  if (ext == ".pcd") return WritePcd(path, scan, PcdEncoding::kBinary);
  if (ext == ".ply") return WritePly(path, scan, PlyEncoding::kBinaryLittleEndian);
  if (ext == ".bin") return WriteKittiBin(path, scan);
  core::ThrowInvalidArgument("unknown point cloud extension '" + ext + "' of " + path +
                             " (expected .pcd, .ply or .bin)");
}

}  // namespace fieldslam::io
