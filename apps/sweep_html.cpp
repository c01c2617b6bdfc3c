// The sweep's HTML page: one file, no scripts or fetched assets; plots as inline SVG.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "apps/sweep_results.hpp"
#include "core/strings.hpp"

namespace fieldslam::apps::sweep {

namespace {

using nlohmann::json;

constexpr double kW = 560, kH = 300, kLeft = 70, kRight = 20, kTop = 20, kBottom = 50;
const char* const kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                               "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

std::string Short(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.3g", v);
  return b;
}

struct Axis {
  double lo = 0.0, hi = 1.0;
  double Map(double v, double a, double b) const { return a + (v - lo) / (hi - lo) * (b - a); }
};

Axis AxisOf(std::vector<double> v) {
  Axis a;
  if (v.empty()) return a;
  a.lo = *std::min_element(v.begin(), v.end());
  a.hi = *std::max_element(v.begin(), v.end());
  const double pad = a.hi > a.lo ? 0.08 * (a.hi - a.lo) : std::max(1e-9, 0.1 * std::abs(a.hi));
  a.lo -= pad;
  a.hi += pad;
  return a;
}

std::string Frame(const std::string& title, const Axis& y, const std::string& y_label,
                  const std::string& x_label) {
  std::string s = "<figure><figcaption>" + core::HtmlEscape(title) + "</figcaption><svg width=\"" +
                  Short(kW) + "\" height=\"" + Short(kH) + "\" viewBox=\"0 0 " + Short(kW) + " " +
                  Short(kH) + "\" xmlns=\"http://www.w3.org/2000/svg\" font-size=\"11\">";
  s += "<rect x=\"" + Short(kLeft) + "\" y=\"" + Short(kTop) + "\" width=\"" +
       Short(kW - kLeft - kRight) + "\" height=\"" + Short(kH - kTop - kBottom) +
       "\" fill=\"none\" stroke=\"#888\"/>";
  for (int k = 0; k <= 4; ++k) {
    const double v = y.lo + (y.hi - y.lo) * k / 4.0;
    const double py = y.Map(v, kH - kBottom, kTop);
    s += "<line x1=\"" + Short(kLeft - 4) + "\" x2=\"" + Short(kLeft) + "\" y1=\"" + Short(py) +
         "\" y2=\"" + Short(py) + "\" stroke=\"#888\"/><text x=\"" + Short(kLeft - 6) + "\" y=\"" +
         Short(py + 4) + "\" text-anchor=\"end\">" + Short(v) + "</text>";
  }
  s += "<text x=\"14\" y=\"" + Short((kTop + kH - kBottom) / 2) + "\" transform=\"rotate(-90 14 " +
       Short((kTop + kH - kBottom) / 2) + ")\" text-anchor=\"middle\">" +
       core::HtmlEscape(y_label) + "</text>";
  s += "<text x=\"" + Short((kLeft + kW - kRight) / 2) + "\" y=\"" + Short(kH - 8) +
       "\" text-anchor=\"middle\">" + core::HtmlEscape(x_label) + "</text>";
  return s;
}

// APE of every successful run against the values of one varied key, a colour per dataset.
std::string KeyPlot(const std::vector<RunRow>& rows, std::size_t key, const std::string& name) {
  std::vector<std::string> values;  // in order of appearance
  std::vector<double> ys;
  std::vector<std::string> datasets;
  for (const RunRow& r : rows) {
    if (r.status != "ok" || !r.ape_rmse_m || key >= r.values.size()) continue;
    if (std::find(values.begin(), values.end(), r.values[key].second) == values.end())
      values.push_back(r.values[key].second);
    if (std::find(datasets.begin(), datasets.end(), r.dataset) == datasets.end())
      datasets.push_back(r.dataset);
    ys.push_back(*r.ape_rmse_m);
  }
  if (ys.empty()) return "";
  const Axis y = AxisOf(ys);
  std::string s = Frame("APE RMSE against " + name, y, "APE RMSE (m)", name);
  const double x0 = kLeft + 40, x1 = kW - kRight - 40;
  const auto px = [&](std::size_t i) {
    const auto n = static_cast<double>(values.size());
    return n == 1 ? (x0 + x1) / 2 : x0 + (x1 - x0) * static_cast<double>(i) / (n - 1.0);
  };
  for (std::size_t i = 0; i < values.size(); ++i)
    s += "<text x=\"" + Short(px(i)) + "\" y=\"" + Short(kH - kBottom + 16) +
         "\" text-anchor=\"middle\">" + core::HtmlEscape(values[i]) + "</text>";
  for (std::size_t d = 0; d < datasets.size(); ++d) {
    const std::string color = kColors[d % 8];
    std::map<std::size_t, std::vector<double>> at;
    for (const RunRow& r : rows) {
      if (r.status != "ok" || !r.ape_rmse_m || key >= r.values.size() || r.dataset != datasets[d])
        continue;
      const std::size_t i =
          std::find(values.begin(), values.end(), r.values[key].second) - values.begin();
      at[i].push_back(*r.ape_rmse_m);
      s += "<circle cx=\"" + Short(px(i)) + "\" cy=\"" +
           Short(y.Map(*r.ape_rmse_m, kH - kBottom, kTop)) + "\" r=\"3\" fill=\"" + color +
           "\" fill-opacity=\"0.6\"/>";
    }
    std::string line;  // the dataset's mean per value
    for (const auto& [i, list] : at) {
      double m = 0.0;
      for (double v : list) m += v;
      m /= static_cast<double>(list.size());
      line += Short(px(i)) + "," + Short(y.Map(m, kH - kBottom, kTop)) + " ";
    }
    s += "<polyline points=\"" + line + "\" fill=\"none\" stroke=\"" + color + "\"/>";
    s += "<text x=\"" + Short(kLeft + 8) + "\" y=\"" +
         Short(kTop + 14 + 13 * static_cast<double>(d)) + "\" fill=\"" + color + "\">" +
         datasets[d] + "</text>";
  }
  return s + "</svg></figure>\n";
}

// Per variant: mean ms per frame against mean APE; the variants no other beats on both.
std::string ParetoPlot(const std::vector<RunRow>& rows) {
  // Only variants whose every run succeeded: a mean over fewer datasets is not comparable.
  std::set<std::size_t> incomplete;
  for (const RunRow& r : rows)
    if (r.status != "ok" || !r.ape_rmse_m || !r.ms_per_frame) incomplete.insert(r.variant);
  std::map<std::size_t, std::pair<std::vector<double>, std::vector<double>>> by;
  for (const RunRow& r : rows)
    if (!incomplete.count(r.variant)) {
      by[r.variant].first.push_back(*r.ms_per_frame);
      by[r.variant].second.push_back(*r.ape_rmse_m);
    }
  struct P {
    std::size_t variant;
    double x, y;
  };
  std::vector<P> points;
  for (const auto& [v, xy] : by) {
    double x = 0.0, y = 0.0;
    for (double a : xy.first) x += a;
    for (double a : xy.second) y += a;
    points.push_back(
        {v, x / static_cast<double>(xy.first.size()), y / static_cast<double>(xy.second.size())});
  }
  if (points.empty()) return "";
  std::vector<double> xs, ys;
  for (const P& p : points) {
    xs.push_back(p.x);
    ys.push_back(p.y);
  }
  const Axis x = AxisOf(xs), y = AxisOf(ys);
  std::string s = Frame(
      "Accuracy against time per variant (mean over its runs; variants with a failed run left "
      "out); red: the Pareto "
      "front",
      y, "APE RMSE (m)", "ms per frame");
  for (int k = 0; k <= 4; ++k) {
    const double v = x.lo + (x.hi - x.lo) * k / 4.0;
    s += "<text x=\"" + Short(x.Map(v, kLeft, kW - kRight)) + "\" y=\"" + Short(kH - kBottom + 16) +
         "\" text-anchor=\"middle\">" + Short(v) + "</text>";
  }
  std::vector<P> front;
  for (const P& p : points) {
    const bool dominated = std::any_of(points.begin(), points.end(), [&](const P& q) {
      return q.x <= p.x && q.y <= p.y && (q.x < p.x || q.y < p.y);
    });
    if (!dominated) front.push_back(p);
  }
  std::sort(front.begin(), front.end(), [](const P& a, const P& b) { return a.x < b.x; });
  std::string line;
  for (const P& p : front)
    line +=
        Short(x.Map(p.x, kLeft, kW - kRight)) + "," + Short(y.Map(p.y, kH - kBottom, kTop)) + " ";
  s += "<polyline points=\"" + line + "\" fill=\"none\" stroke=\"#d62728\"/>";
  for (const P& p : points) {
    const bool on =
        std::any_of(front.begin(), front.end(), [&](const P& f) { return f.variant == p.variant; });
    const double cx = x.Map(p.x, kLeft, kW - kRight), cy = y.Map(p.y, kH - kBottom, kTop);
    s += "<circle cx=\"" + Short(cx) + "\" cy=\"" + Short(cy) + "\" r=\"4\" fill=\"" +
         (on ? "#d62728" : "#777") + "\"/><text x=\"" + Short(cx + 6) + "\" y=\"" + Short(cy - 6) +
         "\">v" + std::to_string(p.variant) + "</text>";
  }
  return s + "</svg></figure>\n";
}

}  // namespace

std::string SweepHtml(const std::vector<RunRow>& rows, const json& manifest,
                      const std::string& provenance, const std::string& variants_table,
                      const std::string& runs_table) {
  int ok = 0;
  for (const RunRow& r : rows) ok += r.status == "ok";
  std::string plots;
  const auto keys = manifest.value("varied_keys", std::vector<std::string>{});
  for (std::size_t k = 0; k < keys.size(); ++k) plots += KeyPlot(rows, k, keys[k]);
  plots += ParetoPlot(rows);
  if (plots.empty())
    plots = "<p>No run has an APE to plot (no ground truth, or none succeeded).</p>";
  return "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>fieldslam sweep</title>"
         "<style>body{font-family:sans-serif;margin:20px;color:#222}table{border-collapse:"
         "collapse;font-size:12px;margin-bottom:16px}td,th{border:1px solid #ccc;padding:2px "
         "6px;text-align:left}th{background:#f0f0f0}tr.bad td{background:#fde}figure{display:"
         "inline-block;margin:8px}figcaption{font-size:13px}</style></head><body>\n"
         "<h1>Sweep results</h1>\n<p>" +
         std::to_string(rows.size()) + " runs, " + std::to_string(ok) + " succeeded. " +
         provenance + "</p>\n<h2>Plots</h2>\n" + plots + "<h2>Per variant</h2>\n" + variants_table +
         "<p>Mean ± sample standard deviation [min, max] over the variant's datasets and repeats "
         "(runs that succeeded).</p>\n<h2>Per run</h2>\n" +
         runs_table + "</body></html>\n";
}

}  // namespace fieldslam::apps::sweep
