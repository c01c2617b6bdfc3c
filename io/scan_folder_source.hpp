#pragma once
/// A plain folder of LiDAR scans: `.pcd`, `.ply` or KITTI `.bin` files (io/point_cloud_io.hpp)
/// taken in natural file-name order (digit runs compare as numbers: 2.pcd < 10.pcd,
/// frame_9.pcd < frame_10.pcd), optionally with a `times.txt` beside them.
///
/// Stamps: with times.txt, line k (blank lines and '#' lines not counted) is the stamp of the
/// k-th scan in seconds (exact decimal, io/stamp_checker.hpp order policy: a duplicated or
/// backward stamp skips its scan with a warning naming times.txt:line; a non-finite one too).
/// times.txt must hold exactly one stamp per scan: a shorter or longer file, or a line that is
/// not a number, throws kInput naming times.txt and the line (pairing by order would shift
/// every later stamp silently). Without times.txt, scan k is stamped k / scan_rate_hz from 0
/// and a warning says so.
///
/// Per-point time: a file's sweep-relative times (earliest point within 1 s of zero) keep their
/// offsets from the file's time zero, which is taken to be the stamp; absolute times (the Ouster
/// frames of shared/data/ouster_moving) become offsets from the earliest point. The stamp of
/// the scan is always the folder's (times.txt or the rate).
///
/// Folder contents: files with other extensions (times.txt, SOURCE.md, imu.csv, ...), hidden
/// files and sub-folders are ignored. Mixed scan extensions (say .bin scans and a map.pcd) are
/// rejected with kInput listing the counts, unless `extension` selects one. Scans are opened
/// only when pulled; an unreadable or malformed scan is skipped with a warning naming the file.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/logger.hpp"
#include "core/time.hpp"
#include "io/measurement_source.hpp"

namespace fieldslam::io {

/// True when `a` sorts before `b` in natural order: runs of digits compare by value (then by
/// fewer leading zeros), other characters bytewise.
bool NaturalLess(std::string_view a, std::string_view b);

/// The files of a scan folder, found without reading the scans.
struct ScanFolderLayout {
  std::string folder;              ///< The folder.
  std::string times_path;          ///< times.txt beside the scans, empty when absent.
  std::string extension;           ///< Extension of the scans taken (".pcd", ".ply", ".bin").
  std::vector<std::string> scans;  ///< Scan files in natural file-name order.
};

/// Lists the scans of `path`. `extension` ("pcd", "ply", "bin", or "" / "auto" for the only one
/// there, case-insensitive) selects the files. Throws kNotFound when `path` is not a folder, kInput
/// naming the folder when it holds no scan of the selected kind or (extension "") several
/// kinds, kInvalidArgument for an unknown `extension`.
ScanFolderLayout FindScanFolderLayout(const std::string& path, const std::string& extension = "");

/// True when `path` is a folder holding at least one .pcd, .ply or .bin file.
bool LooksLikeScanFolder(const std::string& path);

/// Stamps of the scans of a layout, one per scan (ns; nullopt where the scan is skipped):
/// times.txt, or index / scan_rate_hz with a warning when there is none. Throws kInput naming
/// times.txt and the line for a non-number or a count different from the scans',
/// kInvalidArgument for a scan rate that is not positive.
std::vector<std::optional<core::Timestamp>> ReadScanFolderStamps(const ScanFolderLayout& layout,
                                                                 double scan_rate_hz,
                                                                 const core::LoggerPtr& logger);

/// What a scan-folder source reads and how it stamps scans.
struct ScanFolderSourceOptions {
  std::string extension;       ///< "pcd", "ply", "bin" or ""/"auto" (the only kind).
  double scan_rate_hz = 10.0;  ///< Scan rate used when times.txt is missing, Hz.
  double start_s = 0.0;        ///< Window start after the first stamp, s.
  double duration_s = 0.0;     ///< Window length, s (0 = to the end).
};

/// Opens a scan folder as a time-ordered stream of LidarScans (one file open at a time).
/// Throws as FindScanFolderLayout and ReadScanFolderStamps.
std::unique_ptr<MeasurementSource> OpenScanFolder(const std::string& path,
                                                  const ScanFolderSourceOptions& options = {},
                                                  core::LoggerPtr logger = core::NullLogger());

}  // namespace fieldslam::io
