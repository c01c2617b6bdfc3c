// `fieldslam eval`: evo-compatible APE/RPE, KITTI drift, reports, evo's former rpe-for-each,
// and the seed papers' segmentation score and DSM profile comparison. Thin: parse, call eval/,
// print, write files. Inconsistent options are usage errors (exit code 2).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/eval_cli/estimate_labels.hpp"
#include "apps/eval_cli/evo_cli.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/strings.hpp"
#include "eval/dsm_compare.hpp"
#include "eval/kitti_drift.hpp"
#include "eval/report.hpp"
#include "eval/rpe_for_each.hpp"
#include "eval/seed_inputs.hpp"
#include "io/rosbag_io.hpp"

namespace fieldslam::apps {

namespace {

void PrintLines(Console& console, const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) console.Out(line);
}

/// Option checks of the library are usage errors on the command line.
template <typename Fn>
auto AsUsage(Fn&& fn) {
  try {
    return fn();
  } catch (const core::Error& e) {
    if (e.kind() == core::ErrorKind::kInvalidArgument) throw CLI::ValidationError(e.message());
    throw;
  }
}

std::string Stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

void RunApeRpe(Console& console, const eval::EvoCliOptions& o, eval::Metric metric) {
  eval::EvalOptions options = AsUsage([&] { return eval::ToEvalOptions(o, metric); });
  options.keep_positions = !o.report_dir.empty();
  const auto inputs = eval::LoadEvoInputs(o, console.logger());
  const eval::EvalResult r = eval::Evaluate(inputs.first, inputs.second, options, console.logger());
  PrintLines(console, eval::FormatStatsTable(r));
  if (!o.save_results.empty()) {
    core::WriteFileAtomically(o.save_results, eval::ResultToJson(r));
    console.Log(core::LogLevel::kInfo, "results saved to " + o.save_results);
  }
  if (!o.report_dir.empty()) {
    eval::Report report;
    report.reference = inputs.first.source;
    eval::ReportOptions ro;
    ro.ape = options;
    if (metric == eval::Metric::kRpe) ro.rpe = options;
    if (metric == eval::Metric::kRpe) ro.ape.relation = eval::PoseRelation::kTranslation;
    report.estimates.push_back(eval::BuildEstimateReport(inputs.first, inputs.second,
                                                         Stem(o.est_path), ro, console.logger()));
    console.Log(core::LogLevel::kInfo,
                "report written: " + eval::WriteReports(o.report_dir, report));
  }
}

void AddApeRpe(CLI::App& eval_cmd, Console& console, eval::Metric metric) {
  const bool ape = metric == eval::Metric::kApe;
  CLI::App* cmd = eval_cmd.add_subcommand(
      ape ? "ape" : "rpe", ape ? "Absolute pose error, as evo_ape (same options and defaults)"
                               : "Relative pose error, as evo_rpe (same options and defaults)");
  auto options = std::make_shared<eval::EvoCliOptions>();
  eval::AddEvoOptions(*cmd, *options, metric);
  cmd->callback([&console, options, metric] { RunApeRpe(console, *options, metric); });
}

void AddKitti(CLI::App& eval_cmd, Console& console) {
  CLI::App* cmd = eval_cmd.add_subcommand(
      "kitti", "KITTI odometry drift (translation %, rotation deg/100 m over 100..800 m)");
  struct Opts {
    std::string gt;
    std::vector<std::string> results;
    std::string save;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("gt_file", o->gt, "Ground-truth poses (KITTI format)")->required();
  cmd->add_option("result_files", o->results, "Result poses (12 or 13 columns)")->required();
  cmd->add_option("--save_results", o->save, "Write the drift numbers to this JSON file");
  cmd->callback([&console, o] {
    const auto gt = io::ReadKitti(o->gt, "", console.logger());
    std::string json = "{\n  \"ground_truth\": \"" + o->gt + "\",\n  \"results\": [\n";
    for (std::size_t k = 0; k < o->results.size(); ++k) {
      const auto res = io::ReadKitti(o->results[k], "", console.logger());
      const eval::KittiDrift d = eval::ComputeKittiDrift(gt, res);
      char buf[256];
      console.Out(o->results[k]);
      std::snprintf(buf, sizeof(buf), "  translational drift (%%):      %.4f", d.t_drift_percent);
      console.Out(buf);
      std::snprintf(buf, sizeof(buf), "  rotational drift (deg/100 m):  %.4f",
                    d.r_drift_deg_per_100m);
      console.Out(buf);
      std::snprintf(buf, sizeof(buf), "  segments: %zu, ground-truth path %.1f m", d.segments,
                    d.gt_length_m);
      console.Out(buf);
      json += std::string(k ? ",\n" : "") + "    {\"file\": \"" + o->results[k] +
              "\", \"t_drift_percent\": " + core::FormatDouble(d.t_drift_percent) +
              ", \"r_drift_deg_per_100m\": " + core::FormatDouble(d.r_drift_deg_per_100m) +
              ", \"segments\": " + std::to_string(d.segments) + ", \"per_length\": [";
      for (std::size_t i = 0; i < d.per_length.size(); ++i) {
        const auto& l = d.per_length[i];
        std::snprintf(buf, sizeof(buf), "  %4.0f m: %6.3f %%  %6.3f deg/100 m  (%zu segments)",
                      l.length_m, l.t_drift_percent, l.r_drift_deg_per_100m, l.segments);
        console.Out(buf);
        json += std::string(i ? ", " : "") + "{\"length_m\": " + core::FormatDouble(l.length_m) +
                ", \"t_drift_percent\": " + core::FormatDouble(l.t_drift_percent) +
                ", \"r_drift_deg_per_100m\": " + core::FormatDouble(l.r_drift_deg_per_100m) +
                ", \"segments\": " + std::to_string(l.segments) + "}";
      }
      json += "]}";
    }
    json += "\n  ]\n}\n";
    if (!o->save.empty()) core::WriteFileAtomically(o->save, json);
  });
}

/// `fieldslam eval report`'s command line.
struct ReportArgs {
  eval::EvoCliOptions evo;
  std::vector<std::string> estimates;
  std::vector<std::string> labels;
  std::string out = "out/eval";
  double rpe_delta = 1.0;
  std::string rpe_unit = "f";
};

/// Evaluates every estimate; one that cannot be evaluated is listed in the report with the
/// reason (a usage error stops the command). Writes the report, then fails with the first such
/// estimate's error kind (the exit code it would have alone), naming all of them.
void RunReport(const ReportArgs& o, Console& console) {
  eval::EvoCliOptions rpe_cli = o.evo;
  rpe_cli.delta = o.rpe_delta;
  rpe_cli.delta_unit = o.rpe_unit;
  eval::ReportOptions ro;
  ro.ape = AsUsage([&] { return eval::ToEvalOptions(o.evo, eval::Metric::kApe); });
  ro.rpe = AsUsage([&] { return eval::ToEvalOptions(rpe_cli, eval::Metric::kRpe); });
  const std::vector<std::string> labels =
      AsUsage([&] { return eval::EstimateLabels(o.estimates, o.labels); });
  const io::TrajectoryTable ref =
      AsUsage([&] { return eval::LoadEvoReference(o.evo, console.logger()); });
  eval::Report report;
  report.reference = ref.source;
  for (std::size_t k = 0; k < o.estimates.size(); ++k) {
    eval::EvoCliOptions one = o.evo;
    one.est_path = o.estimates[k];
    try {
      report.estimates.push_back(AsUsage([&] {
        const io::TrajectoryTable est = eval::LoadEvoEstimate(one, console.logger());
        return eval::BuildEstimateReport(ref, est, labels[k], ro, console.logger());
      }));
    } catch (const core::Error& e) {
      report.unevaluated.push_back({labels[k], o.estimates[k], e.what(), e.kind()});
      console.Log(core::LogLevel::kWarning, labels[k] + ": not evaluated: " + e.what());
    }
  }
  PrintLines(console, eval::ReportToMarkdown(report));
  const std::string page = eval::WriteReports(o.out, report);
  console.Log(core::LogLevel::kInfo, "report written: " + page);
  if (report.unevaluated.empty()) return;
  std::string names;
  for (const auto& u : report.unevaluated) names += (names.empty() ? "" : ", ") + u.label;
  throw core::Error(report.unevaluated.front().kind, core::ErrorLocation{},
                    std::to_string(report.unevaluated.size()) + " of " +
                        std::to_string(o.estimates.size()) + " estimates not evaluated (" + names +
                        "); the report marks them with the reason: " + page);
}

void AddReport(CLI::App& eval_cmd, Console& console) {
  CLI::App* cmd = eval_cmd.add_subcommand(
      "report",
      "APE + RPE + KITTI drift + per-axis RMSE of one or more estimates against one reference; "
      "writes report.json, report.md and report.html (comparison table for several)");
  auto o = std::make_shared<ReportArgs>();
  auto& e = o->evo;
  cmd->add_option("format", e.format, "tum, kitti or euroc")
      ->required()
      ->check(CLI::IsMember({"tum", "kitti", "euroc"}));
  cmd->add_option("ref_file", e.ref_path, "Reference trajectory")->required();
  cmd->add_option("est_files", o->estimates, "One or more estimates")->required();
  cmd->add_option("--label", o->labels,
                  "Name of an estimate in tables and legends, in the order of the estimates "
                  "(repeatable; default: the file's stem, with parent folders when two stems "
                  "are the same, e.g. a/est and b/est)");
  cmd->add_flag("-a,--align", e.align, "SE(3) Umeyama alignment");
  cmd->add_flag("-s,--correct_scale", e.correct_scale, "Scale correction (Sim(3) with -a)");
  cmd->add_flag("--align_origin", e.align_origin, "Origin alignment");
  cmd->add_option("--n_to_align", e.n_to_align, "Align on the first N poses");
  cmd->add_option("--t_max_diff", e.t_max_diff, "Association window, s (default 0.01)")
      ->each([&e](const std::string&) { e.time_options_given = true; });
  cmd->add_option("--t_offset", e.t_offset, "Offset added to estimate stamps, s")
      ->each([&e](const std::string&) { e.time_options_given = true; });
  cmd->add_option("-d,--delta", o->rpe_delta, "RPE delta (default 1)");
  cmd->add_option("-u,--delta_unit", o->rpe_unit, "RPE delta unit f|m|d|r (default f)")
      ->check(CLI::IsMember({"f", "m", "d", "r"}));
  cmd->add_option("--out", o->out, "Output folder (default out/eval)");
  cmd->footer(
      "An estimate that cannot be evaluated (no stamps in common with the reference, KITTI "
      "files of different lengths, no RPE pair, a degenerate alignment, a missing or malformed "
      "file) is marked with the reason in report.json (not_evaluated), report.md and "
      "report.html; the others are reported.\n"
      "Exit codes: 0 every estimate evaluated; 2 bad command line; 4 bad input data, 5 file not "
      "found, 7 numerical failure (degenerate alignment): of the reference (no report), or of "
      "an estimate not evaluated (the report is written; with several, the first one's code); "
      "6 read/write failure.");
  cmd->callback([&console, o] { RunReport(*o, console); });
}

void AddRpeForEach(CLI::App& eval_cmd, Console& console) {
  CLI::App* cmd = eval_cmd.add_subcommand(
      "rpe-for-each",
      "Mean RPE for each of several sub-sequence sizes, as evo's former evo_rpe-for-each "
      "(pairs of every path length / angle / speed bin chosen on the reference)");
  struct Opts {
    std::string format;
    std::vector<std::string> inputs;
    std::string relation = "trans_part";
    std::string mode = "path";
    std::vector<double> bins;
    std::vector<double> tols;
    bool align = false;
    bool correct_scale = false;
    double t_max_diff = 0.01;
    double t_offset = 0.0;
    std::string save;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("format", o->format, "tum, kitti, euroc or bag")
      ->required()
      ->check(CLI::IsMember({"tum", "kitti", "euroc", "bag"}));
  cmd->add_option("inputs", o->inputs,
                  "REF EST (bag: BAG REF_TOPIC EST_TOPIC, geometry_msgs/PoseStamped topics)")
      ->required();
  cmd->add_option("-r,--pose_relation", o->relation, "trans_part, angle_deg or angle_rad")
      ->check(CLI::IsMember({"trans_part", "angle_deg", "angle_rad"}));
  cmd->add_option("-m,--mode", o->mode,
                  "Sub-sequence measure: path (m, default), angle (deg), "
                  "speed (m/s), angular_speed (deg/s)")
      ->check(CLI::IsMember({"path", "angle", "speed", "angular_speed"}));
  cmd->add_option("-b,--bins", o->bins, "Sub-sequence sizes, e.g. -b 10 20 30 40 50")->required();
  cmd->add_option("-t,--tols", o->tols, "Relative tolerance per bin, e.g. -t 0.1 0.1 0.1 0.1 0.1")
      ->required();
  cmd->add_flag("-a,--align", o->align, "SE(3) Umeyama alignment (implied for euroc, as in evo)");
  cmd->add_flag("-s,--correct_scale", o->correct_scale, "Scale correction (Sim(3) with -a)");
  cmd->add_option("--t_max_diff", o->t_max_diff, "Association window, s (default 0.01)");
  cmd->add_option("--t_offset", o->t_offset, "Offset added to estimate stamps, s");
  cmd->add_option("--save_results", o->save, "Write the per-bin results to this JSON file");
  cmd->callback([&console, o] {
    const std::size_t want = o->format == "bag" ? 3 : 2;
    if (o->inputs.size() != want) {
      throw CLI::ValidationError(o->format == "bag"
                                     ? "rpe-for-each bag takes BAG REF_TOPIC EST_TOPIC"
                                     : "rpe-for-each " + o->format + " takes REF EST");
    }
    if (o->bins.size() != o->tols.size()) {
      throw CLI::ValidationError("--bins and --tols: give as many of one as of the other (" +
                                 std::to_string(o->bins.size()) + " bins, " +
                                 std::to_string(o->tols.size()) + " tolerances)");
    }
    eval::RpeForEachOptions options;
    AsUsage([&] {
      options.relation = eval::ParsePoseRelation(o->relation);
      options.mode = eval::ParseSubsequenceMode(o->mode);
      return 0;
    });
    options.bins = o->bins;
    options.rel_tols = o->tols;
    bool align = o->align;
    if (o->format == "euroc" && !align) {
      align = true;
      console.Log(core::LogLevel::kInfo,
                  "forcing trajectory alignment (EuRoC ground truth is in the IMU frame)");
    }
    options.alignment =
        align ? (o->correct_scale ? eval::AlignmentMode::kSim3 : eval::AlignmentMode::kSE3)
              : (o->correct_scale ? eval::AlignmentMode::kScaleOnly : eval::AlignmentMode::kNone);
    options.association.max_diff_s = o->t_max_diff;
    options.association.offset_s = o->t_offset;
    options.association.by_index = o->format == "kitti";
    std::pair<io::TrajectoryTable, io::TrajectoryTable> inputs;
    if (o->format == "bag") {
      inputs.first = io::ReadBagTrajectory(o->inputs[0], o->inputs[1], console.logger());
      inputs.second = io::ReadBagTrajectory(o->inputs[0], o->inputs[2], console.logger());
    } else {
      eval::EvoCliOptions files;
      files.format = o->format;
      files.ref_path = o->inputs[0];
      files.est_path = o->inputs[1];
      inputs = eval::LoadEvoInputs(files, console.logger());
    }
    const eval::RpeForEachResult r = AsUsage([&] {
      return eval::EvaluateRpeForEach(inputs.first, inputs.second, options, console.logger());
    });
    PrintLines(console, eval::FormatRpeForEach(r));
    if (!o->save.empty()) {
      core::WriteFileAtomically(o->save, eval::RpeForEachToJson(r));
      console.Log(core::LogLevel::kInfo, "results saved to " + o->save);
    }
  });
}

void AddSegScore(CLI::App& eval_cmd, Console& console) {
  CLI::App* cmd = eval_cmd.add_subcommand(
      "segscore",
      "Segmentation accuracy score 1/N sum(100 - |GT - RT| / GT * 100) (%) of width/height "
      "series (CSV with a header row; rows paired in order)");
  struct Opts {
    std::string gt;
    std::string est;
    std::vector<std::string> columns;
    std::string save;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("gt_csv", o->gt, "Ground-truth series (CSV, header row)")->required();
  cmd->add_option("est_csv", o->est, "Recovered series (CSV, same columns and rows)")->required();
  cmd->add_option("--column", o->columns,
                  "Column to score (repeatable; default: width and height, those present)");
  cmd->add_option("--save_results", o->save, "Write the scores to this JSON file");
  cmd->callback([&console, o] {
    const io::CsvTable gt = io::ReadCsvTable(o->gt);
    const io::CsvTable est = io::ReadCsvTable(o->est);
    const std::vector<std::string> columns =
        o->columns.empty() ? eval::DefaultSeriesColumns(gt, est) : o->columns;
    std::vector<eval::SeriesScore> scores;
    char buf[200];
    for (const auto& c : columns) {
      scores.push_back(eval::ScoreSeries(gt, est, c));
      const auto& s = scores.back();
      std::snprintf(buf, sizeof(buf),
                    "segmentation accuracy score (%s): %.3f %%  (N = %zu, mean |GT - RT| %.4g, "
                    "max %.4g)",
                    c.c_str(), s.score_percent, s.count, s.mean_abs_error, s.max_abs_error);
      console.Out(buf);
    }
    if (!o->save.empty()) {
      core::WriteFileAtomically(o->save, eval::SeriesScoresToJson(o->gt, o->est, scores));
      console.Log(core::LogLevel::kInfo, "results saved to " + o->save);
    }
  });
}

/// An elevation raster: ESRI ASCII grids through io's reader (its errors name the line), every
/// other format (GeoTIFF, ...) through GDAL.
eval::ElevationRaster ReadDsm(const std::string& path) {
  if (std::filesystem::path(path).extension() == ".asc")
    return eval::RasterFromGrid(io::ReadEsriAsciiGrid(path));
  return eval::ReadElevationRaster(path);
}

void PrintComparison(const eval::ProfileComparison& r, Console& console) {
  const std::string pearson = r.pearson ? core::FormatDouble(std::round(*r.pearson * 1e4) / 1e4)
                                        : std::string("n/a (a profile is constant)");
  char buf[200];
  std::snprintf(buf, sizeof(buf), "%s: rmse %.4f m, bias %+.4f m, pearson %s (%zu samples)",
                r.name.c_str(), r.rmse_m, r.bias_m, pearson.c_str(), r.samples);
  console.Out(buf);
}

void AddDsm(CLI::App& eval_cmd, Console& console) {
  CLI::App* cmd = eval_cmd.add_subcommand(
      "dsm",
      "RMSE, bias and Pearson r of elevation raster B against A: over A's grid (B resampled "
      "bilinearly) and along profiles, sampled on the line or over a band of A's cells "
      "(--profile-width, the DSM paper's 0.12 m); GeoTIFF, ESRI ASCII or any GDAL raster");
  struct Opts {
    std::string a;
    std::string b;
    std::vector<std::string> profiles;
    double step = 0.5;
    double width = 0.0;
    std::string plot;
    std::string save;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("raster_a", o->a, "Reference elevation raster (.tif, .asc, ...)")->required();
  cmd->add_option("raster_b", o->b, "Compared elevation raster (.tif, .asc, ...)")->required();
  cmd->add_option("--profile", o->profiles,
                  "Profile polyline [NAME:]x0,y0,x1,y1[,x2,y2...] in map units (repeatable)");
  cmd->add_option("--step", o->step, "Sampling step along the profiles, m (default 0.5)");
  cmd->add_option("--profile-width", o->width,
                  "Compare A's cells within width/2 of each profile instead of sampling the "
                  "line, m (the DSM paper: 0.12)");
  cmd->add_option("--plot", o->plot, "Write an SVG plot of A and B along the profiles");
  cmd->add_option("--save_results", o->save, "Write the profile comparison to this JSON file");
  cmd->callback([&console, o] {
    std::vector<eval::Profile> profiles;
    AsUsage([&] {
      for (std::size_t k = 0; k < o->profiles.size(); ++k) {
        profiles.push_back(eval::ParseProfile(o->profiles[k], o->step, k));
      }
      return 0;
    });
    const eval::ElevationRaster a = ReadDsm(o->a);
    const eval::ElevationRaster b = ReadDsm(o->b);
    PrintComparison(eval::CompareOnGrid(a, b).stats, console);
    std::vector<eval::ProfileComparison> results;
    std::vector<eval::BandComparison> bands;
    if (o->width > 0.0) {
      bands = eval::CompareAlongBands(a, b, profiles, o->width);
      for (const auto& band : bands) results.push_back(band.stats);
    } else {
      results = eval::CompareRastersAlongProfiles(a, b, profiles);
    }
    for (const auto& r : results) PrintComparison(r, console);
    if (!o->plot.empty()) {
      if (bands.empty() && !profiles.empty())
        bands = eval::CompareAlongBands(a, b, profiles, a.cell_m);
      core::WriteFileAtomically(o->plot, eval::ProfilePlotSvg(bands));
    }
    if (!o->save.empty()) {
      core::WriteFileAtomically(o->save,
                                eval::ProfileComparisonsToJson(o->a, o->b, profiles, results));
      console.Log(core::LogLevel::kInfo, "results saved to " + o->save);
    }
  });
}

}  // namespace

void AddEvalCommand(CLI::App& app, Console& console) {
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Evaluate trajectories against a reference (evo-compatible APE/RPE, KITTI drift, "
      "reports)");
  cmd->require_subcommand(1);
  AddApeRpe(*cmd, console, eval::Metric::kApe);
  AddApeRpe(*cmd, console, eval::Metric::kRpe);
  AddKitti(*cmd, console);
  AddReport(*cmd, console);
  AddRpeForEach(*cmd, console);
  AddSegScore(*cmd, console);
  AddDsm(*cmd, console);
}

}  // namespace fieldslam::apps
