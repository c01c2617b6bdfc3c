#pragma once
/// Frontends by name: adding a frontend means implementing frontends::Frontend and registering
/// a factory here (DefaultFrontendRegistry) or in the embedding program's own registry.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/calibration.hpp"
#include "core/config.hpp"
#include "core/logger.hpp"
#include "frontends/frontend.hpp"

namespace fieldslam::backends {

/// What a factory gets to build its frontend.
struct FrontendSetup {
  /// Fills an Options struct from the config section of that name (defaults when absent).
  std::function<void(const std::string& section, const core::VisitFn& visit)> load_section =
      [](const std::string&, const core::VisitFn&) {};
  core::SensorRigCalibration calibration;       ///< The dataset's calibration.
  core::LoggerPtr logger = core::NullLogger();  ///< The run's logger.
};

/// Builds a frontend.
using FrontendFactory = std::function<std::unique_ptr<frontends::Frontend>(const FrontendSetup&)>;

/// Name -> factory.
class FrontendRegistry {
 public:
  /// Registers (or replaces) `name`.
  void Register(const std::string& name, const std::string& doc, FrontendFactory factory);
  /// A new frontend; throws kConfig naming the known frontends for an unknown name.
  std::unique_ptr<frontends::Frontend> Create(const std::string& name,
                                              const FrontendSetup& setup) const;
  /// Every frontend of `names`, in that order (duplicates rejected).
  std::vector<std::unique_ptr<frontends::Frontend>> CreateAll(const std::vector<std::string>& names,
                                                              const FrontendSetup& setup) const;
  /// Registered names with their one-line docs.
  std::map<std::string, std::string> Names() const;

 private:
  struct Entry {
    std::string doc;
    FrontendFactory factory;
  };
  std::map<std::string, Entry> entries_;
};

/// The built-in frontends: imu, gnss, odometry, lidar, visual.
FrontendRegistry DefaultFrontendRegistry();

}  // namespace fieldslam::backends
