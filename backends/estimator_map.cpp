// The estimator and saved maps: what the frontends contribute to one, and localization-only
// mode on a loaded one (estimator.mode: localize; docs/LOCALIZATION.md).
#include "backends/estimator.hpp"
#include "core/error.hpp"

namespace fieldslam::backends {

void Estimator::LoadMap(const core::LocalizationMap& map) {
  if (options_.mode != "localize") {
    core::ErrorLocation at;
    at.key = "estimator.mode";
    throw core::Error(core::ErrorKind::kConfig, at,
                      "a map is loaded only to localize on it (mode is " + options_.mode + ")");
  }
  if (newest_stamp_) {
    core::ErrorLocation at;
    at.key = "estimator.mode";
    throw core::Error(core::ErrorKind::kConfig, at,
                      "a map is loaded before the first measurement, not after");
  }
  bool taken = false;
  for (auto& f : frontends_) taken = f->LoadMap(map) || taken;
  if (!taken) {
    core::ErrorLocation at;
    at.key = "estimator.frontends";
    throw core::Error(core::ErrorKind::kConfig, at,
                      "estimator.mode is localize, but none of the frontends localizes on a "
                      "saved map (the lidar frontend does)");
  }
  map_loaded_ = true;
  logger_->Info("estimator: localizing on " + map.name + " (" +
                std::to_string(map.keyframes.size()) + " keyframes); the map is not grown");
}

std::map<std::string, std::string> Estimator::MapSections() const {
  std::map<std::string, std::string> out;
  if (map_loaded_) return out;
  for (const auto& f : frontends_)
    for (auto& [name, bytes] : f->MapSections()) out[name] = std::move(bytes);
  return out;
}

core::Counters Estimator::FrontendCounters(const std::string& name) const {
  for (const auto& f : frontends_)
    if (f->name() == name) return f->Diagnostics();
  return {};
}

std::optional<frontends::StartPose> Estimator::StartPoseOfFrontends() const {
  if (!map_loaded_) return std::nullopt;
  for (const auto& f : frontends_)
    if (auto p = f->MapStartPose()) return p;
  return std::nullopt;
}

}  // namespace fieldslam::backends
