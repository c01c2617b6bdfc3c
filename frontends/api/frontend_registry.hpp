#pragma once
/// Frontends by name. Each frontend folder declares one FrontendModule (its name, doc, config
/// sections and factory); frontends/builtin_frontends.cpp registers the built-in ones, one
/// line each, and an embedding program may register its own. The root config of the
/// `fieldslam` command is built from the registered modules' sections.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/calibration.hpp"
#include "core/config.hpp"
#include "core/logger.hpp"
#include "core/module_registry.hpp"
#include "frontends/api/frontend.hpp"

namespace fieldslam::frontends {

/// What a factory gets to build its frontend.
struct FrontendSetup {
  /// Fills an Options struct from the config section of that name (defaults when absent).
  core::SectionLoadFn load_section = [](const std::string&, const core::VisitFn&) {};
  core::SensorRigCalibration calibration;       ///< The dataset's calibration.
  int window_size = 10;                         ///< backend.window_size, for cross-checks.
  core::LoggerPtr logger = core::NullLogger();  ///< The run's logger.
};

/// Builds a frontend.
using FrontendFactory = std::function<std::unique_ptr<Frontend>(const FrontendSetup&)>;

/// One frontend as its folder declares it.
struct FrontendModule {
  std::string name;                         ///< The name in estimator.frontends.
  std::string doc;                          ///< One line.
  std::vector<core::SectionSpec> sections;  ///< The config sections it reads.
  FrontendFactory factory;
};

/// Name -> module, in registration order (Register, Check, Create, CreateAll, Names,
/// Sections: core/module_registry.hpp).
class FrontendRegistry : public core::ModuleRegistry<FrontendModule> {
 public:
  FrontendRegistry() : ModuleRegistry("estimator.frontends", "frontend") {}
  using ModuleRegistry::Register;
  /// Registers a frontend without config sections of its own (an embedding program's).
  void Register(const std::string& name, const std::string& doc, FrontendFactory factory) {
    Register(FrontendModule{name, doc, {}, std::move(factory)});
  }
};

}  // namespace fieldslam::frontends
