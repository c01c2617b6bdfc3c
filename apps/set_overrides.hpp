#pragma once
/// The `--set key=value` overrides of a command that reads only some config sections
/// (`fieldslam terrain`, `vegetation`, `dataset`): a key of any other section is a config error
/// naming it, with an example of a key the command does read.

#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/error.hpp"

namespace fieldslam::apps {

inline std::vector<core::ConfigOverride> SectionOverrides(const std::vector<std::string>& sets,
                                                          const std::vector<std::string>& sections,
                                                          const std::string& command,
                                                          const std::string& example) {
  std::vector<core::ConfigOverride> overrides;
  for (const std::string& text : sets) {
    core::ConfigOverride o = core::ParseOverride(text);
    bool known = false;
    for (const std::string& s : sections) known = known || o.key.rfind(s + ".", 0) == 0;
    if (!known) {
      std::string names;
      for (const std::string& s : sections) names += (names.empty() ? "" : " and ") + s + ".*";
      core::ErrorLocation at;
      at.file = "--set";
      at.key = o.key;
      throw core::Error(
          core::ErrorKind::kConfig, at,
          "`fieldslam " + command + "` reads only " + names + " keys (e.g. " + example + ")");
    }
    overrides.push_back(o);
  }
  return overrides;
}

}  // namespace fieldslam::apps
