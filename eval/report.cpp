#include "eval/report.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace fieldslam::eval {

namespace {

using nlohmann::json;

json StatsJson(const Statistics& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"sse", s.sse},       {"count", s.count}};
}

json MatrixJson(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

json AlignmentJson(const Alignment& a) {
  return {{"mode", ToString(a.mode)},
          {"scale", a.scale},
          {"rotation", MatrixJson(a.rotation)},
          {"translation", {a.translation.x(), a.translation.y(), a.translation.z()}},
          {"poses_used", a.poses_used},
          {"sim3", MatrixJson(a.Sim3Matrix())}};
}

json ResultJson(const EvalResult& r, bool arrays) {
  json j;
  j["metric"] = ToString(r.options.metric);
  j["title"] = r.title;
  j["ref_name"] = r.ref_name;
  j["est_name"] = r.est_name;
  j["pose_relation"] = OptionName(r.options.relation);
  j["unit"] = r.unit;
  j["stats"] = StatsJson(r.stats);
  j["alignment"] = AlignmentJson(r.alignment);
  j["alignment_transformation_sim3"] = r.alignment.mode == AlignmentMode::kNone
                                           ? json(nullptr)
                                           : MatrixJson(r.alignment.Sim3Matrix());
  j["association"] = {{"by_index", r.association.by_index},
                      {"pairs", r.association.size()},
                      {"max_pairs", r.association.max_pairs},
                      {"unique_reference_poses", r.association.unique_ref},
                      {"t_max_diff_s", r.association.max_diff_s},
                      {"t_offset_s", r.association.offset_s}};
  if (r.options.metric == Metric::kRpe) {
    j["rpe"] = {{"delta", r.options.rpe.delta},
                {"delta_unit", Description(r.options.rpe.unit)},
                {"delta_tol", r.options.rpe.rel_delta_tol},
                {"all_pairs", r.options.rpe.all_pairs},
                {"pairs_from_reference", r.options.rpe.pairs_from_reference}};
  }
  j["reference_path_length_m"] = r.ref_path_length_m;
  j["warnings"] = r.warnings;
  if (arrays) {
    j["error_array"] = r.errors;
    if (!r.error_times_s.empty()) j["seconds_from_start"] = r.error_times_s;
    j["distances_from_start"] = r.error_distances_m;
  }
  return j;
}

json DriftJson(const KittiDrift& d) {
  json per = json::array();
  for (const auto& l : d.per_length) {
    per.push_back({{"length_m", l.length_m},
                   {"segments", l.segments},
                   {"t_drift_percent", l.t_drift_percent},
                   {"r_drift_deg_per_100m", l.r_drift_deg_per_100m}});
  }
  return {{"t_drift_percent", d.t_drift_percent},
          {"r_drift_deg_per_100m", d.r_drift_deg_per_100m},
          {"segments", d.segments},
          {"per_length", per}};
}

std::string Fmt(double v, int prec = 6) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", prec, v);
  return buf;
}

}  // namespace

EstimateReport BuildEstimateReport(const io::TrajectoryTable& ref, const io::TrajectoryTable& est,
                                   const std::string& label, const ReportOptions& options,
                                   const core::LoggerPtr& logger) {
  EstimateReport e;
  e.label = label;
  EvalOptions ape = options.ape;
  ape.metric = Metric::kApe;
  ape.keep_positions = true;
  e.ape = Evaluate(ref, est, ape, logger);
  if (options.rpe) {
    EvalOptions rpe = *options.rpe;
    rpe.metric = Metric::kRpe;
    e.rpe = Evaluate(ref, est, rpe, logger);
  }
  e.axis_rmse = ComputeAxisRmse(e.ape.ref_positions, e.ape.est_positions);
  if (!e.ape.ref_accuracy_m.empty()) {
    e.strata =
        StratifyByAccuracy(e.ape.errors, e.ape.ref_accuracy_m, options.accuracy_thresholds_m);
  }
  if (options.kitti_drift) {
    if (e.ape.ref_path_length_m <= 100.0) {
      e.drift_note = "reference path (" + Fmt(e.ape.ref_path_length_m, 1) +
                     " m) shorter than the shortest KITTI segment (100 m)";
    } else {
      const AlignedPair a = AssociateAndAlign(ref, est, ape);
      try {
        e.drift = ComputeKittiDrift(*a.ref, a.est);
      } catch (const core::Error& err) {
        e.drift_note = err.message();
      }
    }
  }
  return e;
}

std::string ResultToJson(const EvalResult& result, bool include_arrays) {
  return ResultJson(result, include_arrays).dump(2) + "\n";
}

std::string ReportToJson(const Report& report) {
  json j;
  j["title"] = report.title;
  j["reference"] = report.reference;
  j["generator"] = "fieldslam eval";
  json ests = json::array();
  for (const auto& e : report.estimates) {
    json je;
    je["label"] = e.label;
    je["ape"] = ResultJson(e.ape, true);
    if (e.rpe) je["rpe"] = ResultJson(*e.rpe, true);
    je["kitti_drift"] = e.drift ? DriftJson(*e.drift) : json(nullptr);
    if (!e.drift_note.empty()) je["kitti_drift_note"] = e.drift_note;
    je["axis_rmse_m"] = {{"x", e.axis_rmse.x},
                         {"y", e.axis_rmse.y},
                         {"z", e.axis_rmse.z},
                         {"mean", e.axis_rmse.mean}};
    json strata = json::array();
    for (const auto& s : e.strata) {
      strata.push_back(
          {{"label", s.label},
           {"threshold_m", std::isfinite(s.threshold_m) ? json(s.threshold_m) : json(nullptr)},
           {"count", s.count},
           {"stats", s.stats ? StatsJson(*s.stats) : json(nullptr)}});
    }
    je["ape_by_reference_accuracy"] = strata;
    ests.push_back(je);
  }
  j["estimates"] = ests;
  json failed = json::array();
  for (const auto& u : report.unevaluated)
    failed.push_back({{"label", u.label}, {"estimate", u.source}, {"reason", u.reason}});
  j["not_evaluated"] = failed;
  if (!report.sections.empty()) {
    json secs = json::array();
    for (const auto& sec : report.sections) {
      json figures = json::object();
      for (const auto& [k, v] : sec.rows) figures[k] = v;
      secs.push_back({{"title", sec.title}, {"figures", figures}, {"files", sec.files}});
    }
    j["layers"] = secs;
  }
  return j.dump(2) + "\n";
}

std::string FormatStatsTable(const EvalResult& r) {
  std::string out = r.title + "\n\n";
  const std::pair<const char*, double> rows[] = {{"max", r.stats.max},       {"mean", r.stats.mean},
                                                 {"median", r.stats.median}, {"min", r.stats.min},
                                                 {"rmse", r.stats.rmse},     {"sse", r.stats.sse},
                                                 {"std", r.stats.std}};
  for (const auto& [k, v] : rows) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "%10s\t%.6f\n", k, v);
    out += buf;
  }
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%10s\t%zu\n", "count", r.stats.count);
  out += buf;
  return out;
}

namespace {

/// The layer sections as Markdown: a figure table and the file names per section.
std::string SectionsToMarkdown(const std::vector<ReportSection>& sections) {
  std::string md;
  for (const auto& sec : sections) {
    md += "## " + sec.title + "\n\n| figure | value |\n|---|---|\n";
    for (const auto& [k, v] : sec.rows) md += "| " + k + " | " + v + " |\n";
    md += "\n";
    if (!sec.files.empty()) {
      md += "Files:";
      for (const auto& f : sec.files) md += " `" + f + "`";
      md += "\n\n";
    }
  }
  return md;
}

}  // namespace

std::string ReportToMarkdown(const Report& report) {
  std::string md = "# " + report.title + "\n\nReference: `" + report.reference + "`\n\n";
  const std::string u = report.estimates.empty() ? "" : report.estimates[0].ape.unit;
  if (report.estimates.size() + report.unevaluated.size() > 1) {
    md +=
        "## Comparison\n\n| estimate | APE rmse | APE mean | APE median | APE std | APE max |"
        " RPE rmse | drift t (%) | drift r (deg/100 m) |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& e : report.estimates) {
      md += "| " + e.label + " | " + Fmt(e.ape.stats.rmse) + " | " + Fmt(e.ape.stats.mean) + " | " +
            Fmt(e.ape.stats.median) + " | " + Fmt(e.ape.stats.std) + " | " + Fmt(e.ape.stats.max) +
            " | " + (e.rpe ? Fmt(e.rpe->stats.rmse) : "-") + " | " +
            (e.drift ? Fmt(e.drift->t_drift_percent, 3) : "-") + " | " +
            (e.drift ? Fmt(e.drift->r_drift_deg_per_100m, 3) : "-") + " |\n";
    }
    for (const auto& u : report.unevaluated)
      md += "| " + u.label + " | not evaluated | - | - | - | - | - | - | - |\n";
    md += "\n";
  }
  for (const auto& u : report.unevaluated) {
    md += "## " + u.label + "\n\nEstimate: `" + u.source + "`\n\n**Not evaluated:** " + u.reason +
          "\n\n";
  }
  for (const auto& e : report.estimates) {
    md += "## " + e.label + "\n\nEstimate: `" + e.ape.est_name + "`\n\n";
    for (const EvalResult* r : {&e.ape, e.rpe ? &*e.rpe : nullptr}) {
      if (r == nullptr) continue;
      std::string title = r->title;
      for (auto& c : title) c = c == '\n' ? ' ' : c;
      md += "**" + title + "** (" + std::to_string(r->stats.count) + " values)\n\n";
      md += "| rmse | mean | median | std | min | max | sse |\n|---|---|---|---|---|---|---|\n";
      md += "| " + Fmt(r->stats.rmse) + " | " + Fmt(r->stats.mean) + " | " + Fmt(r->stats.median) +
            " | " + Fmt(r->stats.std) + " | " + Fmt(r->stats.min) + " | " + Fmt(r->stats.max) +
            " | " + Fmt(r->stats.sse) + " |\n\n";
    }
    const auto& a = e.ape.alignment;
    md += "Alignment: " + std::string(ToString(a.mode)) + ", scale " + Fmt(a.scale) +
          ", translation (" + Fmt(a.translation.x(), 4) + ", " + Fmt(a.translation.y(), 4) + ", " +
          Fmt(a.translation.z(), 4) + ") m, from " + std::to_string(a.poses_used) +
          " poses. Associated " + std::to_string(e.ape.association.size()) + " of max. " +
          std::to_string(e.ape.association.max_pairs) + " poses.\n\n";
    md += "Per-axis RMSE (m): x " + Fmt(e.axis_rmse.x, 4) + ", y " + Fmt(e.axis_rmse.y, 4) +
          ", z " + Fmt(e.axis_rmse.z, 4) + ", mean " + Fmt(e.axis_rmse.mean, 4) + "\n\n";
    if (e.drift) {
      md += "KITTI drift: " + Fmt(e.drift->t_drift_percent, 3) + " % translation, " +
            Fmt(e.drift->r_drift_deg_per_100m, 3) + " deg/100 m rotation over " +
            std::to_string(e.drift->segments) + " segments.\n\n";
    } else if (!e.drift_note.empty()) {
      md += "KITTI drift: not computed (" + e.drift_note + ").\n\n";
    }
    if (!e.strata.empty()) {
      md += "| APE by reference accuracy | poses | rmse (" + u +
            ") | mean | max |\n"
            "|---|---|---|---|---|\n";
      for (const auto& s : e.strata) {
        md += "| " + s.label + " | " + std::to_string(s.count) + " | " +
              (s.stats ? Fmt(s.stats->rmse) : "-") + " | " + (s.stats ? Fmt(s.stats->mean) : "-") +
              " | " + (s.stats ? Fmt(s.stats->max) : "-") + " |\n";
      }
      md += "\n";
    }
    for (const auto& w : e.ape.warnings) md += "> warning: " + w + "\n\n";
  }
  return md + SectionsToMarkdown(report.sections);
}

std::string WriteReports(const std::string& dir, const Report& report) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    core::ErrorLocation loc;
    loc.file = dir;
    throw core::Error(core::ErrorKind::kIo, loc, "cannot create folder: " + ec.message());
  }
  const std::string base = (std::filesystem::path(dir) / "report").string();
  core::WriteFileAtomically(base + ".json", ReportToJson(report));
  core::WriteFileAtomically(base + ".md", ReportToMarkdown(report));
  core::WriteFileAtomically(base + ".html", ReportToHtml(report));
  return base + ".html";
}

}  // namespace fieldslam::eval
