#include "io/labeled_cloud_io.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "io/file_bytes.hpp"

namespace fieldslam::io {

void WriteLabeledPly(const std::string& path, const std::vector<Eigen::Vector3d>& points,
                     const std::vector<std::uint8_t>& classes,
                     const std::vector<std::array<std::uint8_t, 3>>& colors) {
  if (classes.size() != points.size() || colors.size() != points.size()) {
    core::ErrorLocation loc;
    loc.file = path;
    throw core::Error(core::ErrorKind::kInvalidArgument, loc,
                      "labeled PLY: " + std::to_string(points.size()) + " points but " +
                          std::to_string(classes.size()) + " classes and " +
                          std::to_string(colors.size()) + " colours");
  }
  std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment fieldslam classified points\n"
      "element vertex " +
      std::to_string(points.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "property uchar class\nend_header\n";
  constexpr std::size_t kRecord = 3 * sizeof(float) + 4;
  std::string body(points.size() * kRecord, '\0');
  for (std::size_t i = 0; i < points.size(); ++i) {
    char* r = &body[i * kRecord];
    const float xyz[3] = {static_cast<float>(points[i].x()), static_cast<float>(points[i].y()),
                          static_cast<float>(points[i].z())};
    std::memcpy(r, xyz, sizeof(xyz));  // little-endian hosts (x86_64, aarch64)
    r[12] = static_cast<char>(colors[i][0]);
    r[13] = static_cast<char>(colors[i][1]);
    r[14] = static_cast<char>(colors[i][2]);
    r[15] = static_cast<char>(classes[i]);
  }
  core::WriteFileAtomically(path, header + body);
}

LabeledCloud ReadLabeledPly(const std::string& path) {
  const std::string bytes = ReadFileBytes(path);
  const std::string end = "end_header\n";
  const std::size_t header_end = bytes.find(end);
  if (bytes.rfind("ply\n", 0) != 0 || header_end == std::string::npos)
    core::ThrowInput(path, 1, "not a PLY file (no 'ply' magic or no end_header)");
  const std::string header = bytes.substr(0, header_end);
  const std::string layout =
      "\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "property uchar class\n";
  if (header.find("format binary_little_endian 1.0") == std::string::npos ||
      header.find(layout) == std::string::npos)
    core::ThrowInput(path, std::nullopt,
                     "not a classified-points PLY (binary x y z red green blue class)");
  const std::size_t at = header.find("element vertex ");
  if (at == std::string::npos) core::ThrowInput(path, std::nullopt, "no 'element vertex' line");
  const long long n = std::atoll(header.c_str() + at + 15);
  constexpr std::size_t kRecord = 3 * sizeof(float) + 4;
  const std::size_t body = bytes.size() - header_end - end.size();
  if (n < 0 || static_cast<unsigned long long>(n) > body / kRecord ||
      body != static_cast<std::size_t>(n) * kRecord)
    core::ThrowInput(path, std::nullopt,
                     "header declares " + std::to_string(n) + " vertices (" +
                         std::to_string(static_cast<std::size_t>(std::max(0LL, n)) * kRecord) +
                         " bytes) but the body has " + std::to_string(body) + " bytes");
  LabeledCloud out;
  const char* r = bytes.data() + header_end + end.size();
  for (long long i = 0; i < n; ++i, r += kRecord) {
    float xyz[3];
    std::memcpy(xyz, r, sizeof(xyz));
    out.points.emplace_back(xyz[0], xyz[1], xyz[2]);
    out.colors.push_back({static_cast<std::uint8_t>(r[12]), static_cast<std::uint8_t>(r[13]),
                          static_cast<std::uint8_t>(r[14])});
    out.classes.push_back(static_cast<std::uint8_t>(r[15]));
  }
  return out;
}

}  // namespace fieldslam::io
