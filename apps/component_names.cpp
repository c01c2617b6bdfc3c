#include "apps/component_names.hpp"

#include <algorithm>
#include <cstddef>
#include <optional>

#include "core/error.hpp"

namespace fieldslam::apps {
namespace {

/// The index of the first name the registry refuses (unknown, or listed before), if any.
template <class Registry>
std::optional<std::size_t> FirstBadName(const Registry& registry,
                                        const std::vector<std::string>& names) {
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (registry.Find(names[k]) == nullptr) return k;
    if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(k), names[k]) !=
        names.begin() + static_cast<std::ptrdiff_t>(k))
      return k;
  }
  return std::nullopt;
}

/// The registry's own message, at the list item's place in the file.
template <class Registry>
void CheckNames(const Registry& registry, const std::vector<std::string>& names,
                const std::string& key, const std::string& path,
                const std::vector<core::ConfigOverride>& overrides) {
  const std::optional<std::size_t> bad = FirstBadName(registry, names);
  if (!bad) return;
  try {
    registry.Check(names, path);
  } catch (const core::Error& e) {
    throw core::Error(e.kind(), core::LocateKey(path, overrides, key, bad), e.message());
  }
}

}  // namespace

void CheckComponentNames(const AppConfig& config, const frontends::FrontendRegistry& frontends,
                         const mappers::MapperRegistry& mappers, const std::string& path,
                         const std::vector<core::ConfigOverride>& overrides) {
  CheckNames(frontends, config.estimator.frontends, "estimator.frontends", path, overrides);
  if (config.estimator.frontends.empty()) {
    throw core::Error(core::ErrorKind::kConfig,
                      core::LocateKey(path, overrides, "estimator.frontends"),
                      "no frontend to run");
  }
  CheckNames(mappers, config.mapping.mappers, "mapping.mappers", path, overrides);
}

}  // namespace fieldslam::apps
