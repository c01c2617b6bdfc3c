#pragma once
/// A full evaluation report of one or more estimates against one reference, and its writers:
/// JSON (everything), Markdown (summary, comparison table like evo_res) and one self-contained
/// HTML page with inline SVG plots (no scripts, no network). Pure string producers plus one
/// function that writes the three files atomically.

#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "eval/evaluate.hpp"
#include "eval/kitti_drift.hpp"
#include "eval/seed_metrics.hpp"

namespace fieldslam::eval {

/// Everything computed for one estimate.
struct EstimateReport {
  std::string label;                ///< Short name in tables and legends.
  EvalResult ape;                   ///< APE (always present).
  std::optional<EvalResult> rpe;    ///< RPE, when requested.
  std::optional<KittiDrift> drift;  ///< KITTI drift, when the trajectory is long enough.
  std::string drift_note;           ///< Why drift is absent (e.g. "path shorter than 100 m").
  AxisRmse axis_rmse;               ///< Per-axis RMSE of the APE positions.
  std::vector<Stratum> strata;      ///< APE by reference accuracy (empty without accuracies).
};

/// A section beyond the trajectory's (a map layer): a table of figures and inline SVG plots.
struct ReportSection {
  std::string title;                                      ///< Heading.
  std::vector<std::pair<std::string, std::string>> rows;  ///< (figure, value with unit).
  std::vector<std::string> files;                         ///< Files it describes (names).
  std::vector<std::string> svgs;                          ///< SVG documents shown inline.
};

/// An estimate that could not be evaluated (no stamps in common with the reference, KITTI files
/// of different lengths, a degenerate alignment, a missing or malformed file): the report names
/// it with the reason and reports the others.
struct UnevaluatedEstimate {
  std::string label;                               ///< Short name, as an evaluated one's.
  std::string source;                              ///< The estimate's file.
  std::string reason;                              ///< The error, with its file and line.
  core::ErrorKind kind = core::ErrorKind::kInput;  ///< The error's kind (the exit code).
};

/// A report: one reference, one or more estimates, and optional layer sections.
struct Report {
  std::string title = "fieldslam trajectory evaluation";  ///< Page title.
  std::string reference;                                  ///< Reference source.
  std::vector<EstimateReport> estimates;                  ///< One entry per evaluated estimate.
  std::vector<UnevaluatedEstimate> unevaluated;  ///< The estimates not evaluated, with why.
  std::vector<ReportSection> sections;           ///< Layer sections, after the trajectory's.
};

/// What BuildEstimateReport computes.
struct ReportOptions {
  EvalOptions ape;                 ///< APE options (metric forced to APE).
  std::optional<EvalOptions> rpe;  ///< RPE options (metric forced to RPE), or none.
  bool kitti_drift = true;         ///< Compute KITTI drift when the path allows it.
  std::vector<double> accuracy_thresholds_m = {10.0, 1.0};  ///< Strata bounds, m.
};

/// Runs APE (+ RPE, drift, per-axis RMSE, strata) of one estimate. Drift uses the associated,
/// aligned poses (index pairs of the association) with the devkit's segment lengths; it is
/// skipped with a note when the reference path is shorter than 100 m.
EstimateReport BuildEstimateReport(const io::TrajectoryTable& ref, const io::TrajectoryTable& est,
                                   const std::string& label, const ReportOptions& options,
                                   const core::LoggerPtr& logger = core::NullLogger());

/// JSON of one result in evo's vocabulary ("stats" with rmse ... sse, "alignment", arrays).
std::string ResultToJson(const EvalResult& result, bool include_arrays = true);
/// JSON of a whole report.
std::string ReportToJson(const Report& report);
/// evo-style text table of one result (title, then max mean median min rmse sse std).
std::string FormatStatsTable(const EvalResult& result);
/// Markdown summary: per-estimate sections and, with several estimates, a comparison table.
std::string ReportToMarkdown(const Report& report);
/// One self-contained HTML page with SVG plots.
std::string ReportToHtml(const Report& report);
/// Writes report.json, report.md and report.html into `dir` (created), atomically; returns the
/// path of the HTML page.
std::string WriteReports(const std::string& dir, const Report& report);

}  // namespace fieldslam::eval
