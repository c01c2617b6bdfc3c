#pragma once
/// The estimator over a dataset, as `fieldslam run` and `fieldslam demo` both run it: loads the
/// experiment config strictly, builds the config's frontends and the estimator, streams the
/// dataset through it and writes every output of apps/run_outputs.hpp into the output folder.

#include <optional>
#include <string>
#include <vector>

#include "apps/console.hpp"
#include "apps/run_layers.hpp"
#include "apps/run_outputs.hpp"
#include "eval/report.hpp"

namespace fieldslam::apps {

/// What to run.
struct RunJob {
  std::string config;                     ///< Experiment YAML file.
  std::string dataset;                    ///< Dataset folder (any layout io::OpenDataset reads).
  std::string out;                        ///< Output folder (created; its files are replaced).
  std::vector<std::string> sets;          ///< key=value overrides, applied after the file.
  std::string command = "fieldslam run";  ///< Names the run in the log and the summary.
};

/// A finished run: the record the outputs were written from, the evaluation against the
/// dataset's ground truth (when it has one) and the paths written.
struct RunResult {
  RunRecord record;
  std::optional<eval::EstimateReport> evaluation;
  RunLayers layers;  ///< The mappers' layers (mapping.mappers), with their score.
  std::vector<std::string> written;
};

/// Runs `job` and writes its outputs (run.log also when it fails). Throws core::Error: kConfig
/// for a bad config or an unknown frontend or mapper (before the dataset is opened), kInput when
/// the estimator produced no pose, kIo for the output folder.
RunResult RunEstimator(const RunJob& job, Console& console);

/// The console summary of a run: data, speed (ms per frame, CPU time), keyframes,
/// georeference, APE, RPE and KITTI drift, the files written.
void PrintRunSummary(const RunJob& job, const RunResult& result, Console& console);

}  // namespace fieldslam::apps
