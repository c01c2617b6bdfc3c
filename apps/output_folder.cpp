#include "apps/output_folder.hpp"

#include <system_error>

#include "core/error.hpp"
#include "io/manifest.hpp"

namespace fieldslam::apps {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void FailIo(const fs::path& folder, const std::string& what) {
  core::ErrorLocation location;
  location.file = folder.string();
  throw core::Error(core::ErrorKind::kIo, location, what);
}

// "fieldslam run" of "fieldslam run --config ...".
std::string Verb(const std::string& command) {
  const std::size_t first = command.find(' ');
  if (first == std::string::npos) return command;
  return command.substr(0, command.find(' ', first + 1));
}

bool HoldsDataset(const fs::path& folder) {
  std::error_code ec;
  for (const char* d : {"mav0", "velodyne", "image_0", "sequences"})
    if (fs::is_directory(folder / d, ec)) return true;
  return false;
}

// Removes `rel` inside `folder` (a file, or a folder a simulation wrote), returns the count.
std::size_t Remove(const fs::path& folder, const std::string& rel) {
  const fs::path p = (folder / rel).lexically_normal();
  const fs::path inside = p.lexically_relative(folder.lexically_normal());
  if (inside.empty() || *inside.begin() == "..") return 0;
  std::error_code ec;
  return fs::is_regular_file(p, ec) && fs::remove(p, ec) ? 1 : 0;
}

// Empty sub-folders left by removed files (a simulation's mav0/ tree), deepest first.
void RemoveEmptyFolders(const fs::path& folder) {
  std::vector<fs::path> dirs;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(folder, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_directory(ec)) dirs.push_back(it->path());
  }
  for (auto it = dirs.rbegin(); it != dirs.rend(); ++it) {
    if (fs::is_empty(*it, ec)) fs::remove(*it, ec);
  }
}

}  // namespace

OutputFolder::OutputFolder(std::string folder, std::string command,
                           const std::vector<std::string>& known_outputs, bool replace_dataset,
                           const std::string& refusal, core::Logger& log)
    : folder_(std::move(folder)), command_(std::move(command)) {
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec) FailIo(folder_, "cannot create the output folder: " + ec.message());
  const std::optional<io::Manifest> earlier = io::ReadManifest(folder_.string());
  if (earlier && Verb(earlier->command) != Verb(command_)) {
    FailIo(folder_, "the output folder holds the outputs of `" + earlier->command +
                        "` (manifest.json): write into another folder");
  }
  const bool dataset = HoldsDataset(folder_);
  if (dataset && !replace_dataset) FailIo(folder_, refusal);
  std::size_t removed = 0;
  if (earlier) {
    for (const auto& f : earlier->files) removed += Remove(folder_, f.path);
  }
  for (const auto& name : known_outputs) removed += Remove(folder_, name);
  if (dataset && !earlier) {
    // A simulation of before manifests: its layout, wholesale.
    for (const char* d : {"mav0", "ground_truth"}) {
      const auto n = fs::remove_all(folder_ / d, ec);
      if (n != static_cast<std::uintmax_t>(-1)) removed += static_cast<std::size_t>(n);
    }
  }
  if (removed > 0) {
    RemoveEmptyFolders(folder_);
    log.Info("cleared " + std::to_string(removed) + " files of an earlier run from " +
             folder_.string());
  }
  if (HoldsDataset(folder_)) FailIo(folder_, "cannot clear the earlier dataset in the folder");
  for (const auto& f : io::FilesUnder(folder_.string())) foreign_.insert(f);
  io::Manifest m;
  m.command = command_;
  m.status = "running";
  io::WriteManifest(folder_.string(), m, {});
}

void OutputFolder::Finish(const std::string& status, const std::string& detail) const {
  std::vector<std::string> files;
  for (const auto& f : io::FilesUnder(folder_.string()))
    if (!foreign_.count(f)) files.push_back(f);
  io::Manifest m;
  m.command = command_;
  m.status = status;
  m.detail = detail;
  io::WriteManifest(folder_.string(), m, files);
}

const std::vector<std::string>& RunOutputNames() {
  static const std::vector<std::string> names = {"config.yaml",
                                                 "trajectory.tum",
                                                 "trajectory_kitti.txt",
                                                 "trajectory_enu.tum",
                                                 "trajectory_wgs84.csv",
                                                 "trajectory_utm.csv",
                                                 "report.json",
                                                 "report.md",
                                                 "report.html",
                                                 "diagnostics.json",
                                                 "timing.json",
                                                 "run.log",
                                                 "map.fsmap",
                                                 "point_map.ply",
                                                 "point_map.pcd",
                                                 "water_points.ply",
                                                 "water_layer.geojson",
                                                 "water_profile.csv",
                                                 "water_profile.svg",
                                                 "water_topview.svg",
                                                 "water_path.csv",
                                                 "water_control.csv",
                                                 "water_obstacles.csv",
                                                 "water_score.json",
                                                 "semantic_score.json"};
  return names;
}

}  // namespace fieldslam::apps
