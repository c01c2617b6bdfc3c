// `fieldslam map`: what a saved map (.fsmap, io/map_file.hpp) holds, and its mappers' layers
// written back out as files.
#include <filesystem>
#include <memory>
#include <sstream>

#include "apps/commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/time.hpp"
#include "io/map_file.hpp"

namespace fieldslam::apps {

namespace {

std::string Summary(const std::string& path, const io::SavedMap& map) {
  std::ostringstream s;
  s << path << ": " << map.keyframes.size() << " keyframes";
  if (!map.keyframes.empty())
    s << " from t=" << core::FormatSeconds(map.keyframes.front().stamp_ns) << " to "
      << core::FormatSeconds(map.keyframes.back().stamp_ns) << " s";
  s << "\n  georeference: ";
  if (map.georeference)
    s << "ENU origin " << map.georeference->origin.latitude_deg << ", "
      << map.georeference->origin.longitude_deg << ", " << map.georeference->origin.altitude_m
      << " m";
  else
    s << "none";
  for (const auto& [name, bytes] : map.other_sections)
    s << "\n  section '" << name << "': " << bytes.size() << " bytes";
  s << "\n  layers: " << map.layers.size() << " files";
  for (const io::MapLayerFile& f : map.layers)
    s << "\n    " << f.mapper << ": " << f.name << " (" << f.bytes.size() << " bytes)";
  return s.str();
}

}  // namespace

void AddMapCommand(CLI::App& app, Console& console) {
  auto* cmd = app.add_subcommand(
      "map",
      "Show what a saved map (map.fsmap of `fieldslam run`) holds: keyframes, georeference, "
      "the frontends' sections and the mappers' layers; --layers DIR writes the layers out. "
      "Example: fieldslam map /tmp/run/map.fsmap --layers /tmp/layers");
  auto path = std::make_shared<std::string>();
  auto layers = std::make_shared<std::string>();
  cmd->add_option("map", *path, "The map file (.fsmap)")->required();
  cmd->add_option("--layers", *layers,
                  "Write the mappers' layer files the map carries into this folder (created)");
  cmd->callback([&console, path, layers] {
    const io::SavedMap map = io::ReadMap(*path);
    console.Out(Summary(*path, map));
    if (layers->empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(*layers, ec);
    if (ec) {
      core::ErrorLocation at;
      at.file = *layers;
      throw core::Error(core::ErrorKind::kIo, at, "cannot create the folder: " + ec.message());
    }
    for (const io::MapLayerFile& f : map.layers)
      core::WriteFileAtomically((std::filesystem::path(*layers) / f.name).string(), f.bytes);
    console.Out("wrote " + std::to_string(map.layers.size()) + " layer files into " + *layers);
  });
}

}  // namespace fieldslam::apps
