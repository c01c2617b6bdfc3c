#pragma once
/// The names a config gives its registries (estimator.frontends, mapping.mappers), checked
/// before any data is touched by `fieldslam run` and by `fieldslam config --check` alike.

#include <string>
#include <vector>

#include "apps/app_config.hpp"
#include "core/config.hpp"

namespace fieldslam::apps {

/// Throws kConfig for an unknown or repeated frontend or mapper name (naming the known ones)
/// or an empty estimator.frontends, located at the list item in `path` (file:line:column), or
/// at the `--set KEY=VALUE` of `overrides` that gave the list.
void CheckComponentNames(const AppConfig& config, const frontends::FrontendRegistry& frontends,
                         const mappers::MapperRegistry& mappers, const std::string& path,
                         const std::vector<core::ConfigOverride>& overrides);

}  // namespace fieldslam::apps
