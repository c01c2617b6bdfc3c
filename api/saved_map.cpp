#include "api/saved_map.hpp"

#include <filesystem>

#include "core/error.hpp"
#include "io/file_bytes.hpp"

namespace fieldslam::api {

io::SavedMap SavedMapOf(const backends::Estimator& e) {
  io::SavedMap map;
  for (const backends::KeyframeRecord& k : e.Keyframes())
    map.keyframes.push_back({k.id, k.state.stamp_ns,
                             k.revision >= 0 ? k.published : k.state.T_world_body, k.covariance});
  if (e.geo_origin() && e.geo_alignment())
    map.georeference = io::MapGeoreference{*e.geo_origin(), e.geo_alignment()->T_geo_world};
  map.other_sections = e.MapSections();
  return map;
}

std::vector<io::MapLayerFile> LayerFilesOf(const std::vector<mappers::LayerOutput>& written) {
  std::vector<io::MapLayerFile> out;
  for (const mappers::LayerOutput& o : written)
    for (const std::string& path : o.files)
      out.push_back(
          {o.mapper, std::filesystem::path(path).filename().string(), io::ReadFileBytes(path)});
  return out;
}

std::optional<io::SavedMap> LoadMapToLocalize(backends::Estimator& estimator,
                                              const backends::EstimatorOptions& options,
                                              const std::string& config) {
  if (options.mode != "localize") return std::nullopt;
  if (options.map.empty()) {
    core::ErrorLocation at;
    at.file = config;
    at.key = "estimator.map";
    throw core::Error(core::ErrorKind::kConfig, at,
                      "estimator.mode is localize: name the saved map (.fsmap) to localize on");
  }
  io::SavedMap map = io::ReadMap(options.map);
  estimator.LoadMap(io::ToLocalizationMap(map, options.map));
  return map;
}

}  // namespace fieldslam::api
