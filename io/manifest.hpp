#pragma once
/// The manifest of an output folder (`manifest.json`), so that interrupted work never looks
/// finished: `fieldslam run` and `fieldslam simulate` write it with status `running` before
/// their first output and again, last, with the final status and every file written (size and
/// CRC-32), the command and the time. A folder whose manifest does not say `complete` was
/// interrupted, failed or is still being written; the dataset readers refuse such a dataset
/// (io/dataset.hpp).
///
///   {"format": "fieldslam-manifest", "version": 1, "command": "...", "status": "complete",
///    "detail": "", "written_utc": "2026-12-24T16:00:00Z",
///    "files": [{"path": "trajectory.tum", "bytes": 1234, "crc32": "89abcdef"}, ...]}

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fieldslam::io {

/// File name of the manifest inside its folder.
inline constexpr const char* kManifestName = "manifest.json";

/// One file the folder's producer wrote.
struct ManifestEntry {
  std::string path;          ///< Relative to the folder, '/' separated.
  std::uintmax_t bytes = 0;  ///< Size, bytes.
  std::uint32_t crc32 = 0;   ///< CRC-32 (zlib) of the contents.
};

/// What a folder holds and whether its producer finished.
struct Manifest {
  std::string command;               ///< The command line that wrote the folder.
  std::string status = "running";    ///< running, complete, interrupted or failed.
  std::string detail;                ///< Why it is not complete (the stamp of an interruption).
  std::string written_utc;           ///< When the manifest was written (ISO 8601, UTC).
  std::vector<ManifestEntry> files;  ///< Every file written, in order.

  /// True when the producer finished.
  bool complete() const { return status == "complete"; }
};

/// Writes `folder`/manifest.json atomically. `files` (absolute, or relative to `folder`; files
/// outside `folder` or missing are skipped) are measured now; the time is set now. Throws
/// core::Error kIo when it cannot be written.
void WriteManifest(const std::string& folder, Manifest manifest,
                   const std::vector<std::string>& files);

/// The manifest of `folder`, nullopt when it has none. Throws core::Error kInput naming the
/// file when it is not a fieldslam manifest.
std::optional<Manifest> ReadManifest(const std::string& folder);

/// Every regular file under `folder` (recursively, sorted), manifest excluded, relative paths.
std::vector<std::string> FilesUnder(const std::string& folder);

/// Throws core::Error kInput naming the manifest when `folder` (or, for a mav0 folder, its
/// parent) has a manifest that does not say complete.
void CheckManifestComplete(const std::string& folder);

}  // namespace fieldslam::io
