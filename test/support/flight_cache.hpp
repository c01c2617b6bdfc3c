#pragma once
/// Simulated flights generated once per test run, not once per test process: a cache under the
/// build tree (<build>/test/flight_cache), one folder per fully resolved sim::SimOptions.
///
/// The key is a hash of the options as resolved YAML (core::WriteYaml), plus the simulator
/// library's modification time (a rebuilt simulator never reuses an older flight, even outside
/// ctest); sim::GenerateDataset is deterministic, so the same bytes give the same flight. Test
/// processes asking for the same flight at once take turns on a lock file (flock): the first
/// generates it into a temporary folder and renames it into place, the others wait and reuse
/// it; a half-written folder is never used. ctest empties the cache at the start of each run
/// (the flight_cache fixture, test/CMakeLists.txt) and again at its end unless
/// FIELDSLAM_KEEP_TEST_DATA is set. FIELDSLAM_FLIGHT_CACHE_DIR in the environment moves the
/// cache.

#include <functional>
#include <string>

#include "sim/sim_options.hpp"

namespace fieldslam::test {

/// The folder holding the dataset that sim::GenerateDataset(options, ...) writes, generated on
/// the first request of the test run. Read-only for the caller: other tests share it.
/// `what` names the flight in the message printed when it is generated.
std::string CachedFlight(const sim::SimOptions& options, const std::string& what = "");

/// A shipped sim config (configs/<sim_config>) `adjust`ed, from the cache.
std::string CachedFlight(const std::string& sim_config,
                         const std::function<void(sim::SimOptions&)>& adjust);

/// The cache key of `options`: 16 hex digits.
std::string FlightKey(const sim::SimOptions& options);

/// The cache's folder.
std::string FlightCacheDir();

}  // namespace fieldslam::test
