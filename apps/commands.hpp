#pragma once
/// The subcommands of `fieldslam`; each file registers one on the CLI11 app.
///
/// A subcommand's callback does its work and returns normally on success. Failures are thrown:
/// core::Error (mapped to an exit code by main.cpp, see console.hpp), or CommandFailure for
/// "ran fine but the outcome is a failure" (e.g. an evaluation over its bound).

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>

#include "apps/console.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"

namespace fieldslam::apps {

/// `fieldslam config`: list defaults, check and resolve config files.
void AddConfigCommand(CLI::App& app, Console& console);
/// `fieldslam dataset`: inspect a dataset through the streaming readers.
void AddDatasetCommand(CLI::App& app, Console& console);
/// `fieldslam eval`: trajectory evaluation (APE, RPE, KITTI drift, reports).
void AddEvalCommand(CLI::App& app, Console& console);
/// `fieldslam demo`: the main job on an embedded default, no download needed.
void AddDemoCommand(CLI::App& app, Console& console);
/// `fieldslam map`: a saved map's contents, its mappers' layers written out.
void AddMapCommand(CLI::App& app, Console& console);
/// `fieldslam run`: the estimator over a dataset, trajectories and reports into a folder.
void AddRunCommand(CLI::App& app, Console& console);
/// `fieldslam sweep`: a plan's variants over its datasets, one results table.
void AddSweepCommand(CLI::App& app, Console& console);
/// `fieldslam terrain`: the terrain layer (DEM, DSM, traversability) of one point cloud.
void AddTerrainCommand(CLI::App& app, Console& console);
/// `fieldslam vegetation`: the vegetation layer (trees, plants) of one point cloud.
void AddVegetationCommand(CLI::App& app, Console& console);
/// `fieldslam simulate`: write a synthetic dataset with ground truth (sim/).
void AddSimulateCommand(CLI::App& app, Console& console);

/// sim::GenerateDataset into `dir` with a console progress line per stage, each labelled
/// "<label> <stage>" (simulate_command.cpp; `fieldslam simulate` and `fieldslam demo`), and
/// the folder's manifest (apps/output_folder.hpp; `command` names it). A dataset already in
/// `dir` is replaced only with `overwrite`. Ctrl-C between batches throws Interrupted
/// (apps/interrupt.hpp) with the manifest marked interrupted.
sim::DatasetSummary GenerateWithProgress(const sim::SimOptions& options, const std::string& dir,
                                         const std::string& label, const std::string& command,
                                         bool overwrite, Console& console);

}  // namespace fieldslam::apps
