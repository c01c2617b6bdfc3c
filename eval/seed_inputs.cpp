#include "eval/seed_inputs.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/strings.hpp"

namespace fieldslam::eval {

namespace {

using nlohmann::json;

std::string Header(const io::CsvTable& t) {
  std::string s;
  for (const auto& h : t.header) s += (s.empty() ? "" : ", ") + h;
  return s;
}

}  // namespace

SeriesScore ScoreSeries(const io::CsvTable& gt, const io::CsvTable& est,
                        const std::string& column) {
  const std::vector<double> g = gt.NumericColumn(column);
  const std::vector<double> r = est.NumericColumn(column);
  if (g.size() != r.size()) {
    core::ThrowInput(est.source, std::nullopt,
                     "has " + std::to_string(r.size()) + " rows but the ground truth " + gt.source +
                         " has " + std::to_string(g.size()) +
                         " (rows are paired in order; the series must have equal lengths)");
  }
  if (g.empty()) core::ThrowInput(gt.source, std::nullopt, "no rows to score");
  const std::size_t c = *gt.ColumnIndex(column);
  SeriesScore s;
  s.column = column;
  s.count = g.size();
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (!(g[i] > 0.0)) {
      throw core::Error(
          core::ErrorKind::kInput,
          core::ErrorLocation{gt.source, gt.lines[i], static_cast<std::int64_t>(c + 1),
                              std::nullopt, std::nullopt, column},
          "ground truth must be > 0 for the score (it divides by it), found " +
              core::FormatDouble(g[i]));
    }
    const double e = std::abs(g[i] - r[i]);
    s.mean_abs_error += e;
    s.max_abs_error = std::max(s.max_abs_error, e);
  }
  s.mean_abs_error /= static_cast<double>(g.size());
  s.score_percent = SegmentationAccuracyScore(g, r);
  return s;
}

std::vector<std::string> DefaultSeriesColumns(const io::CsvTable& gt, const io::CsvTable& est) {
  std::vector<std::string> out;
  for (const char* name : {"width", "height"}) {
    if (gt.ColumnIndex(name) && est.ColumnIndex(name)) out.emplace_back(name);
  }
  if (out.empty()) {
    core::ThrowInput(gt.source, gt.header_line,
                     "neither 'width' nor 'height' is a column of both files; name the columns "
                     "with --column (ground truth: " +
                         Header(gt) + "; estimate " + est.source + ": " + Header(est) + ")");
  }
  return out;
}

std::string SeriesScoresToJson(const std::string& gt_path, const std::string& est_path,
                               const std::vector<SeriesScore>& scores) {
  json j;
  j["metric"] = "segmentation_accuracy_score";
  j["formula"] = "1/N sum (100 - |GT - RT| / GT * 100)";
  j["ground_truth"] = gt_path;
  j["estimate"] = est_path;
  j["series"] = json::array();
  for (const auto& s : scores) {
    j["series"].push_back({{"column", s.column},
                           {"count", s.count},
                           {"score_percent", s.score_percent},
                           {"mean_abs_error", s.mean_abs_error},
                           {"max_abs_error", s.max_abs_error}});
  }
  return j.dump(2) + "\n";
}

ElevationRaster RasterFromGrid(const io::AsciiGrid& grid) {
  ElevationRaster r;
  r.rows = grid.rows;
  r.cols = grid.cols;
  r.x0 = grid.x_left;
  r.y0 = grid.y_top;
  r.cell_m = grid.cell_size;
  r.z.resize(grid.values.size());
  std::transform(grid.values.begin(), grid.values.end(), r.z.begin(),
                 [](double v) { return static_cast<float>(v); });
  return r;
}

Profile ParseProfile(const std::string& text, double step_m, std::size_t index) {
  Profile p;
  p.step_m = step_m;
  std::string coords = text;
  const std::size_t colon = text.find(':');
  if (colon != std::string::npos) {
    p.name = std::string(core::Trim(text.substr(0, colon)));
    coords = text.substr(colon + 1);
  }
  if (p.name.empty()) p.name = "profile " + std::to_string(index + 1);
  std::vector<double> v;
  for (std::string_view word : core::Split(coords, ",", false)) {
    const std::optional<double> x = core::ParseDouble(word);
    if (!x || !std::isfinite(*x)) {
      core::ThrowInvalidArgument("--profile '" + text + "': '" + std::string(core::Trim(word)) +
                                 "' is not a finite number");
    }
    v.push_back(*x);
  }
  if (v.size() % 2 != 0 || v.size() < 4) {
    core::ThrowInvalidArgument("--profile '" + text +
                               "': expected x0,y0,x1,y1[,x2,y2...] (2 or more vertices)");
  }
  for (std::size_t k = 0; k < v.size(); k += 2) p.vertices.emplace_back(v[k], v[k + 1]);
  if (!(step_m > 0.0) || !std::isfinite(step_m)) {
    core::ThrowInvalidArgument("--step must be > 0");
  }
  return p;
}

std::string ProfileComparisonsToJson(const std::string& a_path, const std::string& b_path,
                                     const std::vector<Profile>& profiles,
                                     const std::vector<ProfileComparison>& results) {
  json j;
  j["metric"] = "dsm_profile_comparison";
  j["reference"] = a_path;
  j["compared"] = b_path;
  j["profiles"] = json::array();
  for (std::size_t k = 0; k < results.size(); ++k) {
    const auto& r = results[k];
    json vertices = json::array();
    for (const auto& q : profiles.at(k).vertices) vertices.push_back({q.x(), q.y()});
    j["profiles"].push_back({{"name", r.name},
                             {"vertices", vertices},
                             {"step_m", profiles.at(k).step_m},
                             {"samples", r.samples},
                             {"rmse_m", r.rmse_m},
                             {"bias_m", r.bias_m},
                             {"pearson", r.pearson ? json(*r.pearson) : json(nullptr)}});
  }
  return j.dump(2) + "\n";
}

}  // namespace fieldslam::eval
