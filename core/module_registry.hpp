#pragma once
/// Components by name, as their folders declare them: the frontend and mapper registries. A
/// Module has `name`, `doc`, `sections` (std::vector<SectionSpec>, the config sections it
/// reads) and `factory` (a callable taking the registry's setup). Registration keeps order.

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/config.hpp"
#include "core/error.hpp"

namespace fieldslam::core {

template <class Module>
class ModuleRegistry {
 public:
  /// `list_key` is the config key naming the components (e.g. "estimator.frontends"), `kind`
  /// what one is called in messages ("frontend").
  ModuleRegistry(std::string list_key, std::string kind)
      : list_key_(std::move(list_key)), kind_(std::move(kind)) {}

  /// Registers (or replaces) a module; throws kInvalidArgument when it declares a section
  /// (or old section name) another module already reads.
  void Register(Module module) {
    for (const auto& m : modules_) {
      if (m.name == module.name) continue;
      for (const auto& a : m.sections)
        for (const auto& b : module.sections)
          if (a.name == b.name || a.name == b.deprecated_alias ||
              (!a.deprecated_alias.empty() && a.deprecated_alias == b.name))
            throw Error(ErrorKind::kInvalidArgument, ErrorLocation{},
                        kind_ + " '" + module.name + "' declares the section '" + b.name +
                            "' that " + kind_ + " '" + m.name + "' already reads");
    }
    for (auto& m : modules_) {
      if (m.name == module.name) {
        m = std::move(module);
        return;
      }
    }
    modules_.push_back(std::move(module));
  }

  /// Throws kConfig (key `list_key`, naming the known ones) for an unknown or repeated name;
  /// `file` names the config in the message.
  void Check(const std::vector<std::string>& names, const std::string& file = "") const {
    ErrorLocation loc;
    loc.file = file;
    loc.key = list_key_;
    std::set<std::string> seen;
    for (const auto& n : names) {
      if (Find(n) == nullptr) {
        std::string known;
        for (const auto& [k, doc] : Names()) known += (known.empty() ? "" : ", ") + k;
        throw Error(ErrorKind::kConfig, loc,
                    "unknown " + kind_ + " '" + n + "' (known: " + known + ")");
      }
      if (!seen.insert(n).second)
        throw Error(ErrorKind::kConfig, loc, "'" + n + "' is listed twice");
    }
  }

  /// One new component; throws kConfig naming the known ones for an unknown name.
  template <class Setup>
  auto Create(const std::string& name, const Setup& setup) const {
    Check({name});
    return Find(name)->factory(setup);
  }

  /// Every component of `names`, in that order (Check first).
  template <class Setup>
  auto CreateAll(const std::vector<std::string>& names, const Setup& setup) const {
    Check(names);
    std::vector<decltype(Find("")->factory(setup))> out;
    for (const auto& n : names) out.push_back(Find(n)->factory(setup));
    return out;
  }

  /// Registered names with their one-line docs.
  std::map<std::string, std::string> Names() const {
    std::map<std::string, std::string> out;
    for (const auto& m : modules_) out[m.name] = m.doc;
    return out;
  }

  /// Every module's config sections, in registration order.
  std::vector<SectionSpec> Sections() const {
    std::vector<SectionSpec> out;
    for (const auto& m : modules_) out.insert(out.end(), m.sections.begin(), m.sections.end());
    return out;
  }

  /// The module of `name`, or nullptr.
  const Module* Find(const std::string& name) const {
    for (const auto& m : modules_)
      if (m.name == name) return &m;
    return nullptr;
  }

 private:
  std::string list_key_;
  std::string kind_;
  std::vector<Module> modules_;
};

}  // namespace fieldslam::core
