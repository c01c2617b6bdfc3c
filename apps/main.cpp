// fieldslam: the command-line front end. Parses the command line, runs one subcommand and maps
// its errors to the exit codes documented in apps/console.hpp and the README.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "apps/commands.hpp"
#include "apps/console.hpp"
#include "apps/glog_route.hpp"
#include "apps/interrupt.hpp"
#include "core/error.hpp"
#include "core/memory.hpp"

int main(int argc, char** argv) {
  using fieldslam::apps::Console;
  fieldslam::core::KeepFreedMemoryForReuse();
  Console console;
  // Ceres logs through glog: never to the terminal or a file, at debug level to the console.
  const fieldslam::apps::GlogRoute glog(argc > 0 ? argv[0] : "fieldslam", console.logger());
  CLI::App app{
      "fieldslam: factor-graph multi-sensor SLAM for field robots (LiDAR, stereo, IMU, GNSS).\n"
      "Run a subcommand with --help for its options."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "fieldslam 0.1.0");
  bool verbose = false;
  bool quiet = false;
  app.add_flag("-v,--verbose", verbose, "Print debug messages");
  app.add_flag("-q,--quiet", quiet, "Print only warnings and errors");
  app.parse_complete_callback([&] {
    if (verbose && quiet) throw CLI::ValidationError("--verbose and --quiet exclude each other");
    if (verbose) console.set_level(fieldslam::core::LogLevel::kDebug);
    if (quiet) console.set_level(fieldslam::core::LogLevel::kWarning);
  });

  fieldslam::apps::AddDemoCommand(app, console);
  fieldslam::apps::AddEvalCommand(app, console);
  fieldslam::apps::AddDatasetCommand(app, console);
  fieldslam::apps::AddConfigCommand(app, console);
  fieldslam::apps::AddMapCommand(app, console);
  fieldslam::apps::AddRunCommand(app, console);
  fieldslam::apps::AddSimulateCommand(app, console);
  fieldslam::apps::AddSweepCommand(app, console);
  fieldslam::apps::AddTerrainCommand(app, console);
  fieldslam::apps::AddVegetationCommand(app, console);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help or the parse error
    return code == 0 ? fieldslam::apps::kExitOk : fieldslam::apps::kExitUsage;
  } catch (const fieldslam::apps::Interrupted& e) {
    console.Log(fieldslam::core::LogLevel::kWarning, e.what());
    return fieldslam::apps::kExitInterrupted;
  } catch (const fieldslam::core::Error& e) {
    console.Log(fieldslam::core::LogLevel::kError, e.what());
    return fieldslam::apps::ExitCodeFor(e.kind());
  } catch (const std::exception& e) {
    console.Log(fieldslam::core::LogLevel::kError, std::string("unexpected failure: ") + e.what());
    return fieldslam::apps::kExitFailure;
  }
  return fieldslam::apps::kExitOk;
}
