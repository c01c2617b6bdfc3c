#pragma once
/// An estimator and its map file (io/map_file.hpp), shared by api::System and `fieldslam run`.
/// Internal: not installed (it needs the backend's headers).

#include <optional>
#include <string>
#include <vector>

#include "backends/estimator.hpp"
#include "io/map_file.hpp"
#include "mappers/mapper.hpp"

namespace fieldslam::api {

/// The map of a run: every keyframe's pose as last published (the final batch's after
/// Finish), its covariance, the georeference and the frontends' sections.
io::SavedMap SavedMapOf(const backends::Estimator& estimator);

/// The layer files the mappers wrote (read back from their paths), for SavedMap::layers.
/// Throws kNotFound / kIo for a file that cannot be read.
std::vector<io::MapLayerFile> LayerFilesOf(const std::vector<mappers::LayerOutput>& written);

/// estimator.mode localize: reads estimator.map (`config` names the config in errors) and hands
/// it to the estimator; returns it, since a localizing run leaves it as it was. nullopt in mode
/// map. Throws kConfig without a map path, kNotFound / kIo / kInput for the file.
std::optional<io::SavedMap> LoadMapToLocalize(backends::Estimator& estimator,
                                              const backends::EstimatorOptions& options,
                                              const std::string& config);

}  // namespace fieldslam::api
