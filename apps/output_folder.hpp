#pragma once
/// The output folder of a command that writes many files (`run`, `simulate`, `demo`): an
/// earlier run's files are cleared before the first new one is written, so a folder never
/// mixes two runs, and a manifest (io/manifest.hpp) is written first with status `running`
/// and last with the final status and every file, so interrupted work never looks finished.

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "core/logger.hpp"

namespace fieldslam::apps {

/// One command's output folder from creation to its final manifest.
class OutputFolder {
 public:
  /// Creates `folder` when missing and clears the files of an earlier run of the same command
  /// (`fieldslam run`, ...): those its manifest lists, and `known_outputs` (names relative to
  /// `folder`); the manifest of another command is refused (core::Error kIo).
  /// Files of other origin stay and are not listed in the manifest. A folder holding a dataset
  /// (mav0/, velodyne/, image_0/, sequences/) is cleared only when `replace_dataset` (simulate
  /// --overwrite), else refused with `refusal` (core::Error kIo); kIo too when the folder
  /// cannot be created or written.
  OutputFolder(std::string folder, std::string command,
               const std::vector<std::string>& known_outputs, bool replace_dataset,
               const std::string& refusal, core::Logger& log);

  /// Writes the final manifest: `status` complete, interrupted or failed, with `detail`.
  void Finish(const std::string& status, const std::string& detail = "") const;

  /// The folder.
  const std::filesystem::path& path() const { return folder_; }

 private:
  std::filesystem::path folder_;
  std::string command_;
  std::set<std::string> foreign_;  ///< Files that were there before and are not ours.
};

/// The files `fieldslam run` may write (its outputs and the mappers' layers).
const std::vector<std::string>& RunOutputNames();

}  // namespace fieldslam::apps
