#include "apps/sweep_results.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/sweep_provenance.hpp"
#include "core/error.hpp"
#include "io/file_bytes.hpp"

namespace fieldslam::apps::sweep {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::optional<json> ReadJson(const fs::path& path) {
  if (!fs::is_regular_file(path)) return std::nullopt;
  try {
    return json::parse(io::ReadFileBytes(path.string()));
  } catch (const json::exception&) {
    return std::nullopt;  // an unreadable report counts as missing
  }
}

std::optional<double> NumberAt(const json& j, const std::vector<std::string>& path) {
  const json* at = &j;
  for (const std::string& k : path) {
    if (!at->is_object() || !at->contains(k)) return std::nullopt;
    at = &(*at)[k];
  }
  if (at->is_number()) return at->get<double>();
  return std::nullopt;
}

// The last line of the run's console that says what went wrong.
std::string ErrorLine(const fs::path& console) {
  std::ifstream in(console);
  std::string line, last, any;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    any = line;
    if (line.find("error") != std::string::npos) last = line;
  }
  return last.empty() ? any : last;
}

void ReadReport(const json& report, RunRow& row) {
  if (!report.contains("estimates") || !report["estimates"].is_array() ||
      report["estimates"].empty())
    return;
  const json& e = report["estimates"][0];
  row.ape_rmse_m = NumberAt(e, {"ape", "stats", "rmse"});
  row.rpe_rmse_m = NumberAt(e, {"rpe", "stats", "rmse"});
  row.kitti_t_pct = NumberAt(e, {"kitti_drift", "t_drift_percent"});
  row.kitti_r_deg_100m = NumberAt(e, {"kitti_drift", "r_drift_deg_per_100m"});
  if (!report.contains("layers") || !report["layers"].is_array()) return;
  for (const json& sec : report["layers"]) {
    if (!sec.contains("figures") || !sec["figures"].is_object()) continue;
    const std::string title = sec.value("title", std::string("layer"));
    for (const auto& [k, v] : sec["figures"].items()) {
      double x = 0.0;
      if (v.is_number()) {
        x = v.get<double>();
      } else if (v.is_string()) {
        char* end = nullptr;
        const std::string text = v.get<std::string>();
        x = std::strtod(text.c_str(), &end);
        if (end == text.c_str()) continue;
      } else {
        continue;
      }
      row.layers[title + ": " + k] = x;
    }
  }
}

void ReadTiming(const json& t, RunRow& row) {
  row.wall_s = NumberAt(t, {"wall_time_s"});
  row.cpu_s = NumberAt(t, {"cpu_time_s"});
  row.peak_rss_mib = NumberAt(t, {"peak_rss_mib"});
  // Frames: the LiDAR scans, else the stereo frames, else every measurement.
  std::optional<double> frames = NumberAt(t, {"measurements", "lidar"});
  if (!frames) frames = NumberAt(t, {"measurements", "stereo"});
  if (!frames) frames = NumberAt(t, {"measurements_total"});
  if (row.wall_s && frames && *frames > 0) row.ms_per_frame = *row.wall_s * 1e3 / *frames;
  if (t.contains("build") && t["build"].is_object()) {
    row.version = t["build"].value("version", std::string());
    row.git_commit = t["build"].value("git_commit", std::string());
  }
}

// The rows of the manifest's runs (json exceptions propagate to Collect).
std::vector<RunRow> Rows(const fs::path& root, const json& manifest) {
  std::vector<RunRow> rows;
  for (const json& r : manifest["runs"]) {
    RunRow row;
    row.id = r.value("id", std::string());
    row.variant = r.value("variant", std::size_t{0});
    row.dataset = r.value("dataset", std::string());
    row.seed = r.value("seed", 0);
    if (r.contains("values") && r["values"].is_object())
      for (const std::string& key : manifest.value("varied_keys", std::vector<std::string>{}))
        row.values.emplace_back(key, r["values"].value(key, std::string()));
    // Only a plain name: collect reads nothing outside the sweep folder.
    const bool plain =
        !row.id.empty() && row.id[0] != '.' && row.id.find_first_of("/\\") == std::string::npos;
    const fs::path run = root / "runs" / (plain ? row.id : std::string("invalid"));
    std::ifstream status(run / "exit_status");
    if (plain && status >> row.exit_status) {
      row.status = row.exit_status == 0 ? "ok" : "failed";
      if (row.exit_status != 0) row.error = ErrorLine(run / "stdout.txt");
      try {
        if (const auto report = ReadJson(run / "report.json")) ReadReport(*report, row);
        if (const auto timing = ReadJson(run / "timing.json")) ReadTiming(*timing, row);
      } catch (const json::exception&) {
        row.error = "its report.json or timing.json is malformed";
      }
      if (fs::is_regular_file(run / "config.yaml"))
        row.config_sha256 = Sha256OfFile((run / "config.yaml").string());
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

std::vector<RunRow> Collect(const std::string& dir, json* manifest_out) {
  const fs::path root(dir);
  const fs::path manifest_path = root / "sweep.json";
  core::ErrorLocation at;
  at.file = manifest_path.string();
  if (!fs::is_regular_file(manifest_path))
    throw core::Error(core::ErrorKind::kNotFound, at,
                      "not a sweep folder (no sweep.json: write one with fieldslam sweep --plan)");
  const std::optional<json> manifest = ReadJson(manifest_path);
  if (!manifest || !manifest->contains("runs") || !(*manifest)["runs"].is_array())
    throw core::Error(core::ErrorKind::kInput, at, "not a sweep manifest (no runs)");
  std::vector<RunRow> rows;
  try {
    rows = Rows(root, *manifest);
  } catch (const json::exception& e) {
    throw core::Error(core::ErrorKind::kInput, at,
                      std::string("a malformed sweep manifest: ") + e.what());
  }
  if (manifest_out) *manifest_out = *manifest;
  return rows;
}

}  // namespace fieldslam::apps::sweep
