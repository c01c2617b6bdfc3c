#include "apps/eval_cli/estimate_labels.hpp"

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <set>

#include "core/error.hpp"

namespace fieldslam::eval {
namespace {

/// The stem of `path` behind its `depth` nearest parent folders; `complete` says whether the
/// path has no folder left to add.
std::string DefaultLabel(const std::filesystem::path& path, std::size_t depth, bool* complete) {
  std::string label = path.stem().string();
  std::filesystem::path parent = path.parent_path();
  for (std::size_t d = 0; d < depth; ++d) {
    const std::string name = parent.filename().string();
    if (name.empty()) {
      *complete = true;
      return label;
    }
    label = name + "/" + label;
    parent = parent.parent_path();
  }
  *complete = parent.filename().empty();
  return label;
}

}  // namespace

std::vector<std::string> EstimateLabels(const std::vector<std::string>& paths,
                                        const std::vector<std::string>& given) {
  if (given.size() > paths.size()) {
    core::ThrowInvalidArgument("--label: " + std::to_string(given.size()) + " labels for " +
                               std::to_string(paths.size()) + " estimates");
  }
  std::set<std::string> taken;
  for (const auto& label : given) {
    if (label.empty()) core::ThrowInvalidArgument("--label: a label must not be empty");
    if (!taken.insert(label).second)
      core::ThrowInvalidArgument("--label: '" + label + "' is given twice");
  }
  const std::size_t n = paths.size();
  std::vector<std::filesystem::path> normal;
  for (const auto& p : paths) normal.push_back(std::filesystem::path(p).lexically_normal());
  std::vector<std::string> labels(n);
  std::vector<std::size_t> depth(n, 0);
  std::vector<bool> complete(n, false);
  // A default grows while it equals a given label or another path's label (the same path twice
  // would only grow to the root: it is numbered below instead).
  const auto clashes = [&](std::size_t k) {
    for (std::size_t j = 0; j < n; ++j) {
      if (j != k && labels[j] == labels[k] && (j < given.size() || normal[j] != normal[k]))
        return true;
    }
    return false;
  };
  for (;;) {
    for (std::size_t k = 0; k < n; ++k) {
      if (k < given.size()) {
        labels[k] = given[k];
      } else {
        bool done = false;
        labels[k] = DefaultLabel(normal[k], depth[k], &done);
        complete[k] = done;
      }
    }
    bool grew = false;
    for (std::size_t k = given.size(); k < n; ++k) {
      if (!complete[k] && clashes(k)) {
        ++depth[k];
        grew = true;
      }
    }
    if (!grew) break;
  }
  // Paths that are the same (or clash with a given label) all the way up: numbered.
  std::set<std::string> seen(given.begin(), given.end());
  for (std::size_t k = given.size(); k < n; ++k) {
    std::string label = labels[k];
    for (int i = 2; seen.count(label) > 0; ++i) label = labels[k] + " (" + std::to_string(i) + ")";
    seen.insert(label);
    labels[k] = label;
  }
  return labels;
}

}  // namespace fieldslam::eval
