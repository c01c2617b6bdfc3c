#pragma once
/// Trajectory files: TUM, KITTI odometry poses and EuRoC/ASL ground-truth csv, read into a
/// table that keeps what an exact evaluation needs, and written atomically.
///
/// Formats (parsing follows evo's file_interface where evo defines it):
///   TUM    `stamp tx ty tz qx qy qz qw` per line, stamp in seconds, '#' starts a comment line.
///          fieldslam extension: an optional 9th column `accuracy_m`, the reference's
///          self-reported horizontal accuracy (1-sigma, m) used by stratified APE. evo rejects
///          9 columns; fieldslam writes them only when the table has accuracies.
///   KITTI  12 numbers per line, the row-major 3x4 [R|t] of T_world_cam; pose i pairs with pose
///          i of the other file. A 13-column form with a leading frame index (the layout of
///          kitti-odom-eval's results) is accepted. Optional times file: one stamp (s) a line.
///   EuRoC  `timestamp_ns, px, py, pz, qw, qx, qy, qz, ...` (ASL state_groundtruth csv: 17
///          columns; any count >= 8 is accepted, the same on every row).
///
/// Policies, the same for every format: blank lines and lines starting with '#' are skipped;
/// a row with a different number of columns, an unparsable number or a non-finite value
/// (nan, inf) is a core::Error of kind kInput naming "file:line" and the column. Quaternions
/// are normalized before use, as evo does (transformations.quaternion_matrix); a quaternion
/// whose norm is off by more than kQuaternionNormTolerance is still normalized but counted and
/// reported once through the logger; a norm below 1e-9 is an error. KITTI rotations are kept
/// exactly as written (evo does not re-orthonormalize them either).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/logger.hpp"
#include "core/state.hpp"
#include "core/time.hpp"

namespace fieldslam::io {

/// A 3x4 pose [R | t] as stored in a trajectory file (R as read, t in m).
using Pose34 = Eigen::Matrix<double, 3, 4>;

/// The file layouts a trajectory can be read from or written to.
enum class TrajectoryFormat { kTum, kKitti, kEuroc };

/// Lower-case name of a format ("tum", "kitti", "euroc").
const char* ToString(TrajectoryFormat format);
/// The format of a name ("tum", "kitti", "euroc"); throws kInvalidArgument otherwise.
TrajectoryFormat ParseTrajectoryFormat(const std::string& name);

/// Quaternions whose norm deviates from 1 by more than this are reported (still normalized).
inline constexpr double kQuaternionNormTolerance = 1e-3;

/// A trajectory as read from a file, rows in file order.
struct TrajectoryTable {
  std::string source;                                ///< Path (or name) the table was read from.
  TrajectoryFormat format = TrajectoryFormat::kTum;  ///< Layout it was read from.
  std::vector<Pose34> poses;                         ///< T_world_body per row.
  std::vector<double> stamps_s;              ///< Stamps as parsed, s (empty: no time stamps).
  std::vector<core::Timestamp> stamps_ns;    ///< Stamps, exact ns for plain decimals (or empty).
  std::vector<std::int64_t> frame_ids;       ///< KITTI frame index (13-column files), else empty.
  std::vector<double> accuracy_m;            ///< Per-pose accuracy, m (empty when absent).
  std::vector<std::int64_t> lines;           ///< 1-based line number of each row in the source.
  std::size_t renormalized_quaternions = 0;  ///< Rows whose quaternion norm was off > tolerance.

  /// Number of poses.
  std::size_t size() const { return poses.size(); }
  /// True when rows carry time stamps.
  bool has_stamps() const { return !stamps_s.empty(); }
  /// Position of row i, m.
  Eigen::Vector3d position(std::size_t i) const { return poses[i].col(3); }
  /// The table as a core::Trajectory (rotations orthonormalized; stamps 0 when absent).
  core::Trajectory ToTrajectory() const;
};

/// A table from a core::Trajectory (stamps taken from it; rotation matrices from quaternions).
TrajectoryTable FromTrajectory(const core::Trajectory& trajectory, const std::string& name);

/// Reads a TUM file (8 columns, or 9 with accuracy_m).
TrajectoryTable ReadTum(const std::string& path,
                        const core::LoggerPtr& logger = core::NullLogger());
/// Reads a KITTI pose file (12 or 13 columns); `times_path` (optional) gives stamps in s.
TrajectoryTable ReadKitti(const std::string& path, const std::string& times_path = "",
                          const core::LoggerPtr& logger = core::NullLogger());
/// Reads an EuRoC/ASL ground-truth csv (ns, position, quaternion w first, ...).
TrajectoryTable ReadEuroc(const std::string& path,
                          const core::LoggerPtr& logger = core::NullLogger());
/// The format of a trajectory file from its first data row: comma separated = EuRoC, 12
/// numbers = KITTI, 8 = TUM. Throws kInput naming file:line for anything else, kNotFound when
/// the file cannot be opened.
TrajectoryFormat SniffTrajectoryFormat(const std::string& path);
/// Reads a file in the given format.
TrajectoryTable ReadTrajectory(const std::string& path, TrajectoryFormat format,
                               const core::LoggerPtr& logger = core::NullLogger());
/// Parses TUM text already in memory (`name` is used in error locations).
TrajectoryTable ParseTum(const std::string& text, const std::string& name,
                         const core::LoggerPtr& logger = core::NullLogger());

/// Writes TUM atomically: stamps with 9 decimals from stamps_ns (or stamps_s), quaternion
/// from R, `accuracy_m` as a 9th column when present. This is the format fieldslam writes.
void WriteTum(const std::string& path, const TrajectoryTable& table);
/// Writes KITTI poses (12 columns, 17 significant digits) atomically.
void WriteKitti(const std::string& path, const TrajectoryTable& table);
/// Writes an EuRoC-style csv (ns, p, q wxyz) atomically; needs stamps.
void WriteEuroc(const std::string& path, const TrajectoryTable& table);

}  // namespace fieldslam::io
