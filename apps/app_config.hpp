#pragma once
/// The root of an experiment config: one section per component, keys equal to the Options
/// field names. `fieldslam config --defaults` lists it; every run writes it resolved.
/// A subcommand reads only its own sections (core::LoadYamlSection); `fieldslam config
/// --check` reads them all strictly. The frontends' and mappers' sections come from their
/// registries, so a new frontend or mapper brings its sections along.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "apps/run_options.hpp"
#include "backends/backend_options.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "frontends/api/frontend_registry.hpp"
#include "frontends/builtin_frontends.hpp"
#include "io/dataset.hpp"
#include "mappers/mapper_host.hpp"
#include "mappers/mapper_registry.hpp"
#include "sim/sim_options.hpp"

namespace fieldslam::apps {

/// First comment line of every resolved config file.
inline constexpr const char* kConfigHeader = "fieldslam configuration (YAML; keys = option names)";

/// The config sections a registry declares, each with its Options (defaults until loaded).
class ComponentSections {
 public:
  ComponentSections() = default;
  explicit ComponentSections(const std::vector<core::SectionSpec>& specs) {
    for (const auto& s : specs) sections_.emplace_back(s, s.make_defaults());
  }
  void Visit(core::ConfigVisitor& v) {
    for (auto& [spec, options] : sections_)
      v.Section(spec.name.c_str(), *options, spec.doc.c_str(), spec.deprecated_alias.c_str());
  }
  /// The Options of section `name` as T; throws kInvalidArgument when there is none.
  template <class T>
  const T& Get(const std::string& name) const {
    for (const auto& [spec, options] : sections_) {
      if (spec.name != name) continue;
      if (const auto* typed = dynamic_cast<const core::SectionOptionsOf<T>*>(options.get()))
        return typed->value;
    }
    throw core::Error(core::ErrorKind::kInvalidArgument, core::ErrorLocation{},
                      "no config section '" + name + "' of that type");
  }
  const std::vector<std::pair<core::SectionSpec, std::shared_ptr<core::SectionOptions>>>& all()
      const {
    return sections_;
  }

 private:
  std::vector<std::pair<core::SectionSpec, std::shared_ptr<core::SectionOptions>>> sections_;
};

/// Every section a fieldslam config file may hold.
struct AppConfig {
  /// The root of the built-in frontends and mappers.
  AppConfig() : AppConfig(frontends::DefaultFrontendRegistry(), mappers::DefaultMapperRegistry()) {}
  /// The root for the frontends and mappers of `frontend_registry` and `mapper_registry`.
  AppConfig(const frontends::FrontendRegistry& frontend_registry,
            const mappers::MapperRegistry& mapper_registry)
      : frontend_sections(frontend_registry.Sections()),
        mapper_sections(mapper_registry.Sections()) {}

  io::DatasetOptions dataset;            ///< Which dataset layout to read and how.
  backends::EstimatorOptions estimator;  ///< Frontends to run, keyframe policy, priors.
  backends::WindowOptions backend;       ///< Sliding window, solver, final batch.
  ComponentSections frontend_sections;   ///< The frontends' sections (imu, lidar, ...).
  mappers::MappingOptions mapping;       ///< Mappers to run and their queue.
  ComponentSections mapper_sections;     ///< The mappers' sections (point_map, water, ...).
  RunOptions run;                        ///< Outputs of `fieldslam run`.
  sim::SimOptions sim;                   ///< The simulator (fieldslam simulate).

  void Visit(core::ConfigVisitor& v) {
    v.Section("dataset", dataset, "dataset reader: layout, sensors to read, time window");
    v.Section("estimator", estimator, "estimator: frontends to run, keyframe policy, priors");
    v.Section("backend", backend, "sliding window: size, solver, marginalization, final batch");
    frontend_sections.Visit(v);
    v.Section("mapping", mapping, "mappers to run on the optimized keyframes, their queue");
    mapper_sections.Visit(v);
    v.Section("run", run, "fieldslam run: evaluation against ground truth");
    v.Section("sim", sim, "simulator: world, trajectory and sensor models");
  }
};

}  // namespace fieldslam::apps
