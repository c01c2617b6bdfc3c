#include "io/manifest.hpp"

#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace fieldslam::io {
namespace fs = std::filesystem;
namespace {

std::uint32_t Crc32OfFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    core::ErrorLocation location;
    location.file = path.string();
    throw core::Error(core::ErrorKind::kIo, location,
                      "cannot read it to checksum it for the manifest");
  }
  std::vector<char> buffer(1 << 20);
  uLong crc = crc32_z(0L, Z_NULL, 0);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize n = in.gcount();
    if (n > 0)
      crc = crc32_z(crc, reinterpret_cast<const Bytef*>(buffer.data()), static_cast<z_size_t>(n));
  }
  return static_cast<std::uint32_t>(crc);
}

std::string NowUtc() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

std::string Hex(std::uint32_t v) {
  char text[9];
  std::snprintf(text, sizeof(text), "%08x", v);
  return text;
}

// `path` relative to `folder` when it lies inside it, else empty.
std::string Inside(const fs::path& folder, const std::string& path) {
  const fs::path p = fs::path(path).is_absolute() ? fs::path(path) : folder / path;
  const fs::path rel = p.lexically_normal().lexically_relative(folder.lexically_normal());
  if (rel.empty() || *rel.begin() == "..") return "";
  return rel.generic_string();
}

}  // namespace

void WriteManifest(const std::string& folder, Manifest manifest,
                   const std::vector<std::string>& files) {
  const fs::path dir(folder);
  manifest.files.clear();
  for (const auto& f : files) {
    const std::string rel = Inside(dir, f);
    std::error_code ec;
    if (rel.empty() || rel == kManifestName || !fs::is_regular_file(dir / rel, ec)) continue;
    const bool seen = std::any_of(manifest.files.begin(), manifest.files.end(),
                                  [&](const ManifestEntry& e) { return e.path == rel; });
    if (seen) continue;
    manifest.files.push_back({rel, fs::file_size(dir / rel, ec), Crc32OfFile(dir / rel)});
  }
  manifest.written_utc = NowUtc();
  nlohmann::ordered_json j;
  j["format"] = "fieldslam-manifest";
  j["version"] = 1;
  j["command"] = manifest.command;
  j["status"] = manifest.status;
  j["detail"] = manifest.detail;
  j["written_utc"] = manifest.written_utc;
  j["files"] = nlohmann::ordered_json::array();
  for (const auto& e : manifest.files)
    j["files"].push_back({{"path", e.path}, {"bytes", e.bytes}, {"crc32", Hex(e.crc32)}});
  core::WriteFileAtomically((dir / kManifestName).string(), j.dump(1) + "\n");
}

std::optional<Manifest> ReadManifest(const std::string& folder) {
  const fs::path path = fs::path(folder) / kManifestName;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path);
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("format", "") != "fieldslam-manifest" ||
      !j.contains("status") || !j["status"].is_string()) {
    core::ThrowInput(path.string(), std::nullopt,
                     "not a fieldslam manifest (expected JSON with format "
                     "\"fieldslam-manifest\" and a status)");
  }
  Manifest m;
  m.command = j.value("command", "");
  m.status = j["status"].get<std::string>();
  m.detail = j.value("detail", "");
  m.written_utc = j.value("written_utc", "");
  if (j.contains("files") && j["files"].is_array()) {
    for (const auto& f : j["files"]) {
      if (!f.is_object() || !f.contains("path") || !f["path"].is_string()) continue;
      ManifestEntry e;
      e.path = f["path"].get<std::string>();
      if (f.contains("bytes") && f["bytes"].is_number_unsigned())
        e.bytes = f["bytes"].get<std::uintmax_t>();
      if (f.contains("crc32") && f["crc32"].is_string())
        e.crc32 = static_cast<std::uint32_t>(
            std::strtoul(f["crc32"].get<std::string>().c_str(), nullptr, 16));
      m.files.push_back(e);
    }
  }
  return m;
}

std::vector<std::string> FilesUnder(const std::string& folder) {
  std::vector<std::string> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(folder, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string rel = it->path().lexically_relative(folder).generic_string();
    if (rel != kManifestName) files.push_back(rel);
  }
  std::sort(files.begin(), files.end());
  return files;
}

void CheckManifestComplete(const std::string& folder) {
  fs::path dir = fs::path(folder).lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();
  std::error_code ec;
  std::optional<Manifest> m = ReadManifest(dir.string());
  fs::path where = dir;
  if (!m && dir.filename() == "mav0") {
    where = dir.parent_path();
    m = ReadManifest(where.string());
  }
  if (!m || m->complete()) return;
  core::ThrowInput((where / kManifestName).string(), std::nullopt,
                   "the folder is incomplete: its producer (" + m->command + ") says '" +
                       m->status + "'" + (m->detail.empty() ? "" : " (" + m->detail + ")") +
                       "; write it again");
}

}  // namespace fieldslam::io
