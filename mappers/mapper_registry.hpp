#pragma once
/// Mappers by name, like frontends (frontends/api/frontend_registry.hpp): each mapper folder
/// declares one MapperModule (name, doc, config sections, factory); DefaultMapperRegistry
/// registers the built-in ones, one line each, and an embedding program may register its own.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/calibration.hpp"
#include "core/config.hpp"
#include "core/logger.hpp"
#include "core/module_registry.hpp"
#include "mappers/mapper.hpp"

namespace fieldslam::mappers {

/// What a factory gets to build its mapper.
struct MapperSetup {
  /// Fills an Options struct from the config section of that name (defaults when absent).
  core::SectionLoadFn load_section = [](const std::string&, const core::VisitFn&) {};
  core::LoggerPtr logger = core::NullLogger();  ///< The run's logger.
  core::SensorRigCalibration calibration;       ///< The dataset's sensors (cameras, extrinsics).
};

/// Builds a mapper.
using MapperFactory = std::function<std::unique_ptr<Mapper>(const MapperSetup&)>;

/// One mapper as its folder declares it.
struct MapperModule {
  std::string name;                         ///< The name in mapping.mappers.
  std::string doc;                          ///< One line.
  std::vector<core::SectionSpec> sections;  ///< The config sections it reads.
  MapperFactory factory;
};

/// Name -> module, in registration order (Register, Check, Create, CreateAll, Names,
/// Sections: core/module_registry.hpp).
class MapperRegistry : public core::ModuleRegistry<MapperModule> {
 public:
  MapperRegistry() : ModuleRegistry("mapping.mappers", "mapper") {}
  using ModuleRegistry::Register;
  /// Registers a mapper without config sections of its own.
  void Register(const std::string& name, const std::string& doc, MapperFactory factory) {
    Register(MapperModule{name, doc, {}, std::move(factory)});
  }
};

/// The built-in mappers: point_map, water, semantic, terrain, vegetation.
MapperRegistry DefaultMapperRegistry();

}  // namespace fieldslam::mappers
