#include "core/counters.hpp"

#include "core/error.hpp"

namespace fieldslam::core {

double Counters::at(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) {
    std::string known;
    for (const auto& [k, v] : values_) known += (known.empty() ? "" : ", ") + k;
    throw Error(ErrorKind::kInvalidArgument, ErrorLocation{},
                "no counter '" + name + "' (counters: " + (known.empty() ? "none" : known) + ")");
  }
  return it->second;
}

}  // namespace fieldslam::core
