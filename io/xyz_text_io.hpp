#pragma once
/// Text point lists: one point a line, values separated by commas, semicolons or blanks
/// (libpointmatcher's .csv clouds, CloudCompare / MeshLab .xyz and .txt exports).
///
/// An optional header row (the first data line when it is not all numbers) names the columns;
/// names map to LidarPoint members as in io/point_cloud_io.hpp (x y z, intensity, ring, t) and
/// other columns (normals, colours) are ignored. Without a header the first three columns are
/// x, y, z and the rest is ignored. Blank lines and lines starting with '#' or "//" are skipped.
/// A time column is read as float64 (seconds under PointTimeUnit::kAuto).

#include <string>

#include "io/point_cloud_io.hpp"

namespace fieldslam::io {

/// Reads a text point list. Throws kNotFound when missing; kInput naming the file and line for a
/// header without x, y and z, or a row with too few columns or a value that is not a number.
/// NaN/inf points are dropped and counted (io/point_cloud_io.hpp).
PointCloudReadResult ReadXyzText(const std::string& path,
                                 const PointCloudReadOptions& options = {});

}  // namespace fieldslam::io
