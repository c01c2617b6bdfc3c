#pragma once
/// A classified point cloud as a binary PLY: x y z (float32), red green blue (uchar) and a
/// `class` (uchar) property per vertex, readable by CloudCompare, MeshLab, Open3D and PDAL.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace fieldslam::io {

/// Writes `points` (m) with one class id and one RGB colour per point (equal lengths) to
/// `path` atomically. Throws kInvalidArgument for mismatched lengths, kIo when it cannot write.
void WriteLabeledPly(const std::string& path, const std::vector<Eigen::Vector3d>& points,
                     const std::vector<std::uint8_t>& classes,
                     const std::vector<std::array<std::uint8_t, 3>>& colors);

/// A classified point cloud as read back.
struct LabeledCloud {
  std::vector<Eigen::Vector3d> points;              ///< Positions, m.
  std::vector<std::uint8_t> classes;                ///< Class id per point.
  std::vector<std::array<std::uint8_t, 3>> colors;  ///< RGB per point.
};

/// Reads a PLY written by WriteLabeledPly (that layout only). Throws kNotFound / kIo, and
/// kInput naming the file for another layout or a body shorter or longer than the header says.
LabeledCloud ReadLabeledPly(const std::string& path);

}  // namespace fieldslam::io
