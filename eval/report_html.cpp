// The self-contained HTML report: inline CSS and SVG only (no scripts, fonts or network).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/strings.hpp"
#include "eval/report.hpp"

namespace fieldslam::eval {

namespace {

constexpr const char* kColors[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e",
                                   "#9467bd", "#8c564b", "#e377c2", "#17becf"};
constexpr std::size_t kMaxPoints = 2000;  // per polyline; longer series are strided

std::string Escape(const std::string& s) { return core::HtmlEscape(s); }

std::string Num(double v, int prec = 2) {
  char b[48];
  std::snprintf(b, sizeof(b), "%.*f", prec, v);
  return b;
}

std::string Short(double v) {
  char b[48];
  std::snprintf(b, sizeof(b), "%.4g", v);
  return b;
}

/// Tick positions at a 1-2-5 step giving about `target` ticks over [lo, hi].
std::vector<double> NiceTicks(double lo, double hi, int target) {
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) {
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

/// A 2-D plot area mapping data to SVG pixels, with gridded, labelled axes.
class Plot {
 public:
  /// `right` is the right margin in pixels (room for a colour bar).
  Plot(double w, double h, bool equal_aspect, double right = 16.0)
      : w_(w), h_(h), right_(right), equal_(equal_aspect) {}
  void Extend(double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0_ = std::min(x0_, x);
    x1_ = std::max(x1_, x);
    y0_ = std::min(y0_, y);
    y1_ = std::max(y1_, y);
  }
  void Finish() {
    if (!(x1_ >= x0_)) x0_ = 0, x1_ = 1;
    if (!(y1_ >= y0_)) y0_ = 0, y1_ = 1;
    if (x1_ - x0_ < 1e-9) x0_ -= 0.5, x1_ += 0.5;
    if (y1_ - y0_ < 1e-9) y0_ -= 0.5, y1_ += 0.5;
    const double pad_x = 0.03 * (x1_ - x0_), pad_y = 0.05 * (y1_ - y0_);
    x0_ -= equal_ ? pad_x : 0.0;
    x1_ += equal_ ? pad_x : 0.0;
    y0_ -= pad_y;
    y1_ += pad_y;
    if (equal_) {
      // A flat trajectory gets a lower figure (the given height is the largest).
      const double fit = PlotWidth() * (y1_ - y0_) / (x1_ - x0_) + kTop + kBottom;
      h_ = std::clamp(fit, 260.0, h_);
    }
    sx_ = PlotWidth() / (x1_ - x0_);
    sy_ = PlotHeight() / (y1_ - y0_);
    if (equal_) {
      // One scale for both axes; the shorter data extent is centred and the visible range
      // widened to the full plot area, so the axis labels stay true.
      sx_ = sy_ = std::min(sx_, sy_);
      const double cx = 0.5 * (x0_ + x1_), cy = 0.5 * (y0_ + y1_);
      x0_ = cx - 0.5 * PlotWidth() / sx_;
      x1_ = cx + 0.5 * PlotWidth() / sx_;
      y0_ = cy - 0.5 * PlotHeight() / sy_;
      y1_ = cy + 0.5 * PlotHeight() / sy_;
    }
  }
  double X(double x) const { return kLeft + (x - x0_) * sx_; }
  double Y(double y) const { return h_ - kBottom - (y - y0_) * sy_; }
  std::string Open(const std::string& title, const std::string& xlabel,
                   const std::string& ylabel) const {
    std::string s = "<figure><figcaption>" + Escape(title) + "</figcaption><svg width=\"" +
                    Num(w_, 0) + "\" height=\"" + Num(h_, 0) + "\" viewBox=\"0 0 " + Num(w_, 0) +
                    " " + Num(h_, 0) + "\">";
    for (double t : NiceTicks(x0_, x1_, 6)) {
      s += Line(X(t), kTop, X(t), h_ - kBottom, "#e4e4e4") +
           Text(X(t), h_ - kBottom + 14, Short(t), "middle");
    }
    for (double t : NiceTicks(y0_, y1_, 6)) {
      s += Line(kLeft, Y(t), w_ - right_, Y(t), "#e4e4e4") +
           Text(kLeft - 4, Y(t) + 4, Short(t), "end");
    }
    s += "<rect x=\"" + Num(kLeft) + "\" y=\"" + Num(kTop) + "\" width=\"" + Num(PlotWidth()) +
         "\" height=\"" + Num(PlotHeight()) + "\" fill=\"none\" stroke=\"#999\"/>";
    s += Text(kLeft + PlotWidth() / 2, h_ - 6, xlabel, "middle") + "<text x=\"14\" y=\"" +
         Num(kTop + PlotHeight() / 2) + "\" transform=\"rotate(-90 14 " +
         Num(kTop + PlotHeight() / 2) + ")\" text-anchor=\"middle\">" + Escape(ylabel) + "</text>";
    return s;
  }
  static std::string Text(double x, double y, const std::string& t, const char* anchor) {
    return "<text x=\"" + Num(x) + "\" y=\"" + Num(y) + "\" text-anchor=\"" + anchor + "\">" +
           Escape(t) + "</text>";
  }
  static std::string Line(double x1, double y1, double x2, double y2, const char* color) {
    return "<line x1=\"" + Num(x1, 1) + "\" y1=\"" + Num(y1, 1) + "\" x2=\"" + Num(x2, 1) +
           "\" y2=\"" + Num(y2, 1) + "\" stroke=\"" + color + "\"/>";
  }
  std::string Polyline(const std::vector<double>& xs, const std::vector<double>& ys,
                       const char* color, double width = 1.5) const {
    std::string s = "<polyline fill=\"none\" stroke=\"" + std::string(color) +
                    "\" stroke-width=\"" + Num(width, 1) + "\" points=\"";
    const std::size_t step = std::max<std::size_t>(1, xs.size() / kMaxPoints);
    for (std::size_t i = 0; i < xs.size(); i += step) {
      s += Num(X(xs[i]), 1) + "," + Num(Y(ys[i]), 1) + " ";
    }
    if (!xs.empty()) s += Num(X(xs.back()), 1) + "," + Num(Y(ys.back()), 1);
    return s + "\"/>";
  }
  double width() const { return w_; }
  double top() const { return kTop; }
  double bottom() const { return h_ - kBottom; }

 private:
  static constexpr double kLeft = 64.0, kTop = 10.0, kBottom = 40.0;
  double PlotWidth() const { return w_ - kLeft - right_; }
  double PlotHeight() const { return h_ - kTop - kBottom; }
  double w_, h_, right_;
  bool equal_;
  double x0_ = INFINITY, x1_ = -INFINITY, y0_ = INFINITY, y1_ = -INFINITY;
  double sx_ = 1, sy_ = 1;
};

/// The horizontal plane of a trajectory: the two axes of largest extent, in x, y, z order
/// (x-y for ENU worlds, x-z for KITTI's camera frame with y down).
std::pair<int, int> TopPlane(const std::vector<Eigen::Vector3d>& positions) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& q : positions) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const Eigen::Vector3d extent = positions.empty() ? Eigen::Vector3d(1, 1, 0) : hi - lo;
  int drop = 2;
  for (int a = 0; a < 2; ++a) {
    if (extent(a) < extent(drop)) drop = a;
  }
  return drop == 0 ? std::pair{1, 2} : drop == 1 ? std::pair{0, 2} : std::pair{0, 1};
}

std::string Legend(const std::vector<std::pair<std::string, const char*>>& items) {
  std::string s = "<p class=\"legend\">";
  for (const auto& [name, color] : items) {
    s += "<span style=\"color:" + std::string(color) + "\">&#9632;</span> " + Escape(name) + " ";
  }
  return s + "</p>";
}

/// Viridis-like colour ramp for t in [0, 1].
std::string Ramp(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double stops[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  const double f = t * 4.0;
  const int i = std::min(3, static_cast<int>(f));
  const double a = f - i;
  char b[16];
  std::snprintf(b, sizeof(b), "#%02x%02x%02x",
                static_cast<int>(stops[i][0] + a * (stops[i + 1][0] - stops[i][0])),
                static_cast<int>(stops[i][1] + a * (stops[i + 1][1] - stops[i][1])),
                static_cast<int>(stops[i][2] + a * (stops[i + 1][2] - stops[i][2])));
  return b;
}

std::vector<double> TimeAxis(const EvalResult& r, std::string& label) {
  if (!r.error_times_s.empty()) {
    label = "time from start (s)";
    return r.error_times_s;
  }
  if (r.error_distances_m.size() == r.errors.size()) {
    label = "distance along the reference (m)";
    return r.error_distances_m;
  }
  label = "index";
  std::vector<double> x(r.errors.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i);
  return x;
}

const char* kAxisName[3] = {"x", "y", "z"};

std::string TopView(const Report& report) {
  Plot p(900, 560, true);
  const auto& first = report.estimates.front().ape;
  const auto [u, v] = TopPlane(first.ref_positions);
  for (const auto& q : first.ref_positions) p.Extend(q(u), q(v));
  for (const auto& e : report.estimates) {
    for (const auto& q : e.ape.est_positions) p.Extend(q(u), q(v));
  }
  p.Finish();
  std::string s = p.Open(std::string("Top view (") + kAxisName[u] + "-" + kAxisName[v] +
                             "), estimate aligned as in APE",
                         std::string(kAxisName[u]) + " (m)", std::string(kAxisName[v]) + " (m)");
  auto xy = [u = u, v = v](const std::vector<Eigen::Vector3d>& w, std::vector<double>& xs,
                           std::vector<double>& ys) {
    xs.clear();
    ys.clear();
    for (const auto& q : w) {
      xs.push_back(q(u));
      ys.push_back(q(v));
    }
  };
  std::vector<double> xs, ys;
  xy(first.ref_positions, xs, ys);
  s += p.Polyline(xs, ys, "#555", 2.5);
  std::vector<std::pair<std::string, const char*>> legend = {{"reference", "#555"}};
  for (std::size_t k = 0; k < report.estimates.size(); ++k) {
    xy(report.estimates[k].ape.est_positions, xs, ys);
    s += p.Polyline(xs, ys, kColors[k % 8]);
    legend.emplace_back(report.estimates[k].label, kColors[k % 8]);
  }
  return s + "</svg>" + Legend(legend) + "</figure>";
}

std::string ErrorOverTime(const Report& report, bool rpe) {
  Plot p(900, 300, false);
  std::string xlabel;
  bool any = false;
  for (const auto& e : report.estimates) {
    const EvalResult* r = rpe ? (e.rpe ? &*e.rpe : nullptr) : &e.ape;
    if (r == nullptr) continue;
    any = true;
    const auto t = TimeAxis(*r, xlabel);
    for (std::size_t i = 0; i < t.size(); ++i) p.Extend(t[i], r->errors[i]);
    p.Extend(t.empty() ? 0 : t[0], 0.0);
  }
  if (!any) return "";
  p.Finish();
  const EvalResult& r0 = rpe ? *report.estimates.front().rpe : report.estimates.front().ape;
  std::string title = r0.title;
  std::replace(title.begin(), title.end(), '\n', ' ');
  std::string s =
      p.Open(title, xlabel,
             (rpe ? "RPE" : "APE") + std::string(" (") + (r0.unit.empty() ? "-" : r0.unit) + ")");
  std::vector<std::pair<std::string, const char*>> legend;
  for (std::size_t k = 0; k < report.estimates.size(); ++k) {
    const auto& e = report.estimates[k];
    const EvalResult* r = rpe ? (e.rpe ? &*e.rpe : nullptr) : &e.ape;
    if (r == nullptr) continue;
    s += p.Polyline(TimeAxis(*r, xlabel), r->errors, kColors[k % 8], 1.2);
    legend.emplace_back(e.label + " (rmse " + Short(r->stats.rmse) + ")", kColors[k % 8]);
  }
  return s + "</svg>" + Legend(legend) + "</figure>";
}

std::string PerAxis(const EstimateReport& e) {
  Plot p(900, 300, false);
  std::string xlabel;
  const auto t = TimeAxis(e.ape, xlabel);
  std::vector<double> d[3];
  for (std::size_t i = 0; i < e.ape.est_positions.size(); ++i) {
    const Eigen::Vector3d v = e.ape.est_positions[i] - e.ape.ref_positions[i];
    for (int a = 0; a < 3; ++a) {
      d[a].push_back(v(a));
      p.Extend(t[i], v(a));
    }
  }
  p.Finish();
  std::string s = p.Open("Per-axis position error of " + e.label + " (estimate - reference)",
                         xlabel, "error (m)");
  const char* c[3] = {"#d62728", "#2ca02c", "#1f77b4"};
  for (int a = 0; a < 3; ++a) s += p.Polyline(t, d[a], c[a], 1.2);
  return s + "</svg>" +
         Legend({{"x (rmse " + Short(e.axis_rmse.x) + " m)", c[0]},
                 {"y (rmse " + Short(e.axis_rmse.y) + " m)", c[1]},
                 {"z (rmse " + Short(e.axis_rmse.z) + " m)", c[2]}}) +
         "</figure>";
}

std::string ColoredPath(const EstimateReport& e) {
  Plot p(900, 560, true, 96.0);
  const auto [u, v] = TopPlane(e.ape.ref_positions);
  for (const auto& q : e.ape.ref_positions) p.Extend(q(u), q(v));
  for (const auto& q : e.ape.est_positions) p.Extend(q(u), q(v));
  p.Finish();
  std::string s = p.Open("Estimate " + e.label + " coloured by APE (" +
                             (e.ape.unit.empty() ? "-" : e.ape.unit) + "), reference in grey",
                         std::string(kAxisName[u]) + " (m)", std::string(kAxisName[v]) + " (m)");
  std::vector<double> xs, ys;
  for (const auto& q : e.ape.ref_positions) {
    xs.push_back(q(u));
    ys.push_back(q(v));
  }
  s += p.Polyline(xs, ys, "#bbb", 1.0);
  const double lo = e.ape.stats.min;
  const double hi = e.ape.stats.max;
  const auto& pos = e.ape.est_positions;
  const std::size_t step = std::max<std::size_t>(1, pos.size() / kMaxPoints);
  for (std::size_t i = 0; i + step < pos.size(); i += step) {
    const double t = hi > lo ? (e.ape.errors[i] - lo) / (hi - lo) : 0.0;
    s += "<line x1=\"" + Num(p.X(pos[i](u)), 1) + "\" y1=\"" + Num(p.Y(pos[i](v)), 1) + "\" x2=\"" +
         Num(p.X(pos[i + step](u)), 1) + "\" y2=\"" + Num(p.Y(pos[i + step](v)), 1) +
         "\" stroke=\"" + Ramp(t) + "\" stroke-width=\"3\"/>";
  }
  // Colour bar in the right margin: max at the top, min at the bottom.
  const double bar_x = p.width() - 80, bar_top = p.top() + 20;
  const double bar_h = std::min(20.0, (p.bottom() - bar_top) / 10.0);
  for (int k = 0; k < 10; ++k) {
    s += "<rect x=\"" + Num(bar_x) + "\" y=\"" + Num(bar_top + (9 - k) * bar_h) +
         "\" width=\"14\" height=\"" + Num(bar_h) + "\" fill=\"" + Ramp(k / 9.0) + "\"/>";
  }
  const std::string unit = e.ape.unit.empty() ? "" : " " + e.ape.unit;
  s += Plot::Text(bar_x + 18, bar_top + 10, Short(hi) + unit, "start") +
       Plot::Text(bar_x + 18, bar_top + 10 * bar_h, Short(lo) + unit, "start") +
       Plot::Text(bar_x, bar_top - 6, "APE", "start");
  return s + "</svg></figure>";
}

std::string StatsRow(const std::string& name, const Statistics& st) {
  return "<tr><td>" + Escape(name) + "</td><td>" + Short(st.rmse) + "</td><td>" + Short(st.mean) +
         "</td><td>" + Short(st.median) + "</td><td>" + Short(st.std) + "</td><td>" +
         Short(st.min) + "</td><td>" + Short(st.max) + "</td><td>" + Short(st.sse) + "</td><td>" +
         std::to_string(st.count) + "</td></tr>";
}

}  // namespace

namespace {

/// The layer sections: a figure table, the file names and the section's SVG plots inline.
std::string SectionsToHtml(const std::vector<ReportSection>& sections) {
  std::string h;
  for (const auto& sec : sections) {
    h += "<h2>" + Escape(sec.title) + "</h2><table><tr><th>figure</th><th>value</th></tr>";
    for (const auto& [k, v] : sec.rows)
      h += "<tr><td>" + Escape(k) + "</td><td>" + Escape(v) + "</td></tr>";
    h += "</table>";
    if (!sec.files.empty()) {
      h += "<p>Files:";
      for (const auto& f : sec.files) h += " <code>" + Escape(f) + "</code>";
      h += "</p>";
    }
    for (const auto& svg : sec.svgs) h += "<figure>" + svg + "</figure>\n";
  }
  return h;
}

}  // namespace

std::string ReportToHtml(const Report& report) {
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
      Escape(report.title) +
      "</title><style>body{font-family:sans-serif;max-width:980px;margin:2em auto;color:#222}"
      "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;"
      "text-align:right}td{white-space:nowrap}td:first-child,th:first-child{text-align:left}"
      "figure{margin:1.5em 0}figcaption{font-weight:bold;margin-bottom:.3em}svg "
      "text{font-size:11px;fill:#333}"
      ".legend{font-size:13px}.warn{color:#a00}</style></head><body>\n<h1>" +
      Escape(report.title) + "</h1>\n<p>Reference: <code>" + Escape(report.reference) +
      "</code></p>\n";
  if (!report.unevaluated.empty()) {
    h += "<h2>Not evaluated</h2><table><tr><th>estimate</th><th>file</th><th>reason</th></tr>";
    for (const auto& u : report.unevaluated) {
      h += "<tr><td>" + Escape(u.label) + "</td><td><code>" + Escape(u.source) +
           "</code></td><td class=\"warn\" style=\"white-space:normal;text-align:left\">" +
           Escape(u.reason) + "</td></tr>";
    }
    h += "</table>\n";
  }
  if (report.estimates.empty()) {
    return h + "<p>No estimate" + (report.unevaluated.empty() ? "" : " evaluated") +
           ".</p></body></html>\n";
  }
  h += "<h2>Statistics</h2><table><tr><th>estimate / metric</th><th>rmse</th><th>mean</th>"
       "<th>median</th><th>std</th><th>min</th><th>max</th><th>sse</th><th>count</th></tr>";
  for (const auto& e : report.estimates) {
    h += StatsRow(e.label + " APE (" + (e.ape.unit.empty() ? "-" : e.ape.unit) + ")", e.ape.stats);
    if (e.rpe) {
      h += StatsRow(e.label + " RPE (" + (e.rpe->unit.empty() ? "-" : e.rpe->unit) + ")",
                    e.rpe->stats);
    }
  }
  h += "</table><table><tr><th>estimate</th><th>alignment</th><th>scale</th>"
       "<th>RMSE x (m)</th><th>y (m)</th><th>z (m)</th><th>mean (m)</th>"
       "<th>KITTI drift t (%)</th><th>r (deg/100 m)</th></tr>";
  for (const auto& e : report.estimates) {
    h += "<tr><td>" + Escape(e.label) + "</td><td>" + ToString(e.ape.alignment.mode) + "</td><td>" +
         Short(e.ape.alignment.scale) + "</td><td>" + Short(e.axis_rmse.x) + "</td><td>" +
         Short(e.axis_rmse.y) + "</td><td>" + Short(e.axis_rmse.z) + "</td><td>" +
         Short(e.axis_rmse.mean) + "</td><td>" +
         (e.drift ? Num(e.drift->t_drift_percent, 3) : "-") + "</td><td>" +
         (e.drift ? Num(e.drift->r_drift_deg_per_100m, 3) : "-") + "</td></tr>";
  }
  h += "</table>\n";
  for (const auto& e : report.estimates) {
    if (!e.strata.empty()) {
      h += "<h3>" + Escape(e.label) +
           ": APE by reference accuracy</h3><table><tr><th>stratum"
           "</th><th>rmse</th><th>mean</th><th>median</th><th>std</th><th>min</th><th>max</th>"
           "<th>sse</th><th>count</th></tr>";
      for (const auto& s : e.strata) {
        if (s.stats) {
          h += StatsRow(s.label, *s.stats);
        } else {
          h += "<tr><td>" + Escape(s.label) + "</td><td colspan=\"8\">no pose</td></tr>";
        }
      }
      h += "</table>";
    }
    for (const auto& w : e.ape.warnings) h += "<p class=\"warn\">" + Escape(w) + "</p>";
    if (!e.drift && !e.drift_note.empty()) {
      h += "<p>KITTI drift of " + Escape(e.label) + " not computed: " + Escape(e.drift_note) +
           "</p>";
    }
  }
  h += "<h2>Plots</h2>" + TopView(report) + ErrorOverTime(report, false) +
       ErrorOverTime(report, true);
  for (const auto& e : report.estimates) h += PerAxis(e) + ColoredPath(e);
  return h + SectionsToHtml(report.sections) + "</body></html>\n";
}

}  // namespace fieldslam::eval
