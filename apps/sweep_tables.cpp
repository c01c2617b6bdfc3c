// The sweep's tables: per run and per variant (mean and spread over datasets and repeats), as
// CSV, Markdown and one self-contained HTML page with plots (inline SVG: a metric against each
// varied key, the Pareto front of accuracy against time).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>

#include "apps/sweep_results.hpp"
#include "core/atomic_file.hpp"
#include "core/strings.hpp"

namespace fieldslam::apps::sweep {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Column {
  std::string name;
  std::function<std::string(const RunRow&)> cell;
};

std::string Opt(const std::optional<double>& v) { return v ? core::FormatDouble(*v) : ""; }

std::vector<std::string> LayerKeys(const std::vector<RunRow>& rows) {
  std::set<std::string> keys;
  for (const RunRow& r : rows)
    for (const auto& [k, v] : r.layers) keys.insert(k);
  return {keys.begin(), keys.end()};
}

std::vector<Column> Columns(const std::vector<RunRow>& rows, const json& manifest) {
  std::vector<Column> c = {{"id", [](const RunRow& r) { return r.id; }},
                           {"variant", [](const RunRow& r) { return std::to_string(r.variant); }}};
  const auto keys = manifest.value("varied_keys", std::vector<std::string>{});
  for (std::size_t i = 0; i < keys.size(); ++i)
    c.push_back({keys[i], [i](const RunRow& r) {
                   return i < r.values.size() ? r.values[i].second : std::string();
                 }});
  c.push_back({"dataset", [](const RunRow& r) { return r.dataset; }});
  c.push_back({"seed", [](const RunRow& r) { return r.seed ? std::to_string(r.seed) : ""; }});
  c.push_back({"status", [](const RunRow& r) { return r.status; }});
  c.push_back({"exit_status", [](const RunRow& r) {
                 return r.exit_status >= 0 ? std::to_string(r.exit_status) : "";
               }});
  c.push_back({"ape_rmse_m", [](const RunRow& r) { return Opt(r.ape_rmse_m); }});
  c.push_back({"rpe_rmse_m", [](const RunRow& r) { return Opt(r.rpe_rmse_m); }});
  c.push_back({"kitti_t_pct", [](const RunRow& r) { return Opt(r.kitti_t_pct); }});
  c.push_back({"kitti_r_deg_100m", [](const RunRow& r) { return Opt(r.kitti_r_deg_100m); }});
  for (const std::string& k : LayerKeys(rows))
    c.push_back({k, [k](const RunRow& r) {
                   const auto it = r.layers.find(k);
                   return it == r.layers.end() ? std::string() : core::FormatDouble(it->second);
                 }});
  c.push_back({"ms_per_frame", [](const RunRow& r) { return Opt(r.ms_per_frame); }});
  c.push_back({"wall_s", [](const RunRow& r) { return Opt(r.wall_s); }});
  c.push_back({"cpu_s", [](const RunRow& r) { return Opt(r.cpu_s); }});
  c.push_back({"peak_rss_mib", [](const RunRow& r) { return Opt(r.peak_rss_mib); }});
  c.push_back({"config_sha256", [](const RunRow& r) { return r.config_sha256; }});
  c.push_back({"version", [](const RunRow& r) { return r.version; }});
  c.push_back({"git_commit", [](const RunRow& r) { return r.git_commit; }});
  c.push_back({"error", [](const RunRow& r) { return r.error; }});
  return c;
}

std::string CsvCell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

// Markdown table cells, or HTML text; a line break would end a table row.
std::string Escape(const std::string& s, bool markdown) {
  std::string one_line = s;
  std::replace(one_line.begin(), one_line.end(), '\n', ' ');
  if (!markdown) return core::HtmlEscape(one_line);
  std::string out;
  for (char ch : one_line) out += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return out;
}

/// Mean, sample std, min, max of what is set.
struct Spread {
  int n = 0;
  double mean = 0.0, std = 0.0, min = 0.0, max = 0.0;
};

Spread SpreadOf(const std::vector<double>& v) {
  Spread s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(s.std / static_cast<double>(v.size() - 1)) : 0.0;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

struct VariantSummary {
  std::size_t variant = 0;
  std::vector<std::pair<std::string, std::string>> values;
  int runs = 0, ok = 0;
  Spread ape, rpe, ms;
};

std::vector<VariantSummary> Summaries(const std::vector<RunRow>& rows) {
  std::map<std::size_t, std::vector<const RunRow*>> by;
  for (const RunRow& r : rows) by[r.variant].push_back(&r);
  std::vector<VariantSummary> out;
  for (const auto& [v, list] : by) {
    VariantSummary s;
    s.variant = v;
    s.values = list.front()->values;
    std::vector<double> ape, rpe, ms;
    for (const RunRow* r : list) {
      ++s.runs;
      if (r->status != "ok") continue;
      ++s.ok;
      if (r->ape_rmse_m) ape.push_back(*r->ape_rmse_m);
      if (r->rpe_rmse_m) rpe.push_back(*r->rpe_rmse_m);
      if (r->ms_per_frame) ms.push_back(*r->ms_per_frame);
    }
    s.ape = SpreadOf(ape);
    s.rpe = SpreadOf(rpe);
    s.ms = SpreadOf(ms);
    out.push_back(s);
  }
  return out;
}

// Four significant digits: the CSV keeps every digit.
std::string Short(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.4g", v);
  return b;
}

std::string Cell(const Spread& s) {
  if (s.n == 0) return "";
  return Short(s.mean) + " ± " + Short(s.std) + " [" + Short(s.min) + ", " + Short(s.max) +
         "] (n " + std::to_string(s.n) + ")";
}

std::string ValuesText(const std::vector<std::pair<std::string, std::string>>& values) {
  std::string t;
  for (const auto& [k, v] : values) t += (t.empty() ? "" : ", ") + k + "=" + v;
  return t.empty() ? "(base config)" : t;
}

std::string Csv(const std::vector<RunRow>& rows, const std::vector<Column>& cols) {
  std::string out;
  for (std::size_t i = 0; i < cols.size(); ++i) out += (i ? "," : "") + CsvCell(cols[i].name);
  out += "\n";
  for (const RunRow& r : rows) {
    for (std::size_t i = 0; i < cols.size(); ++i) out += (i ? "," : "") + CsvCell(cols[i].cell(r));
    out += "\n";
  }
  return out;
}

std::string ProvenanceText(const json& m, bool markdown);

std::string Provenance(const json& m, bool markdown) {
  try {
    return ProvenanceText(m, markdown);
  } catch (const json::exception&) {
    return "(the manifest's provenance is malformed)";
  }
}

std::string ProvenanceText(const json& m, bool markdown) {
  std::ostringstream s;
  const json machine = m.value("machine", json::object());
  const json build = m.value("fieldslam", json::object());
  s << "fieldslam " << build.value("version", "?") << " (commit " << build.value("git_commit", "?")
    << "); machine: " << machine.value("cores", 0) << " cores, " << machine.value("model", "?")
    << "; plan " << m.value("plan", "?") << ", base config " << m.value("base_config", "?") << "; "
    << m.value("inputs", json::object()).size() << " input files checksummed in sweep.json";
  return Escape(s.str(), markdown);
}

std::string Markdown(const std::vector<RunRow>& rows, const std::vector<Column>& cols,
                     const json& manifest) {
  std::string out = "# Sweep results\n\n" + Provenance(manifest, true) + "\n\n## Per variant\n\n";
  out += "| variant | values | runs ok | APE RMSE (m) | RPE RMSE (m) | ms per frame |\n";
  out += "|---|---|---|---|---|---|\n";
  for (const VariantSummary& v : Summaries(rows))
    out += "| " + std::to_string(v.variant) + " | " + Escape(ValuesText(v.values), true) + " | " +
           std::to_string(v.ok) + " / " + std::to_string(v.runs) + " | " + Cell(v.ape) + " | " +
           Cell(v.rpe) + " | " + Cell(v.ms) + " |\n";
  out +=
      "\nMean ± sample standard deviation [min, max] over the variant's datasets and repeats "
      "(runs that succeeded).\n\n## Per run\n\n|";
  for (const Column& c : cols) out += " " + Escape(c.name, true) + " |";
  out += "\n|";
  for (std::size_t i = 0; i < cols.size(); ++i) out += "---|";
  out += "\n";
  for (const RunRow& r : rows) {
    out += "|";
    for (const Column& c : cols) out += " " + Escape(c.cell(r), true) + " |";
    out += "\n";
  }
  return out;
}

}  // namespace

std::string SweepHtml(const std::vector<RunRow>& rows, const json& manifest,
                      const std::string& provenance, const std::string& variants_table,
                      const std::string& runs_table);

std::vector<std::string> WriteTables(const std::string& dir, const std::vector<RunRow>& rows,
                                     const json& manifest) {
  const std::vector<Column> cols = Columns(rows, manifest);
  const fs::path root(dir);
  std::vector<std::string> written;
  const auto write = [&](const std::string& name, const std::string& text) {
    core::WriteFileAtomically((root / name).string(), text);
    written.push_back((root / name).string());
  };
  write("results.csv", Csv(rows, cols));
  write("results.md", Markdown(rows, cols, manifest));
  std::string variants =
      "<table><tr><th>variant</th><th>values</th><th>runs ok</th><th>APE RMSE "
      "(m)</th><th>RPE RMSE (m)</th><th>ms per frame</th></tr>\n";
  for (const VariantSummary& v : Summaries(rows))
    variants += "<tr><td>" + std::to_string(v.variant) + "</td><td>" +
                Escape(ValuesText(v.values), false) + "</td><td>" + std::to_string(v.ok) + " / " +
                std::to_string(v.runs) + "</td><td>" + Escape(Cell(v.ape), false) + "</td><td>" +
                Escape(Cell(v.rpe), false) + "</td><td>" + Escape(Cell(v.ms), false) +
                "</td></tr>\n";
  variants += "</table>\n";
  std::string runs = "<table><tr>";
  for (const Column& c : cols) runs += "<th>" + Escape(c.name, false) + "</th>";
  runs += "</tr>\n";
  for (const RunRow& r : rows) {
    runs += r.status == "ok" ? "<tr>" : "<tr class=\"bad\">";
    for (const Column& c : cols) runs += "<td>" + Escape(c.cell(r), false) + "</td>";
    runs += "</tr>\n";
  }
  runs += "</table>\n";
  write("results.html", SweepHtml(rows, manifest, Provenance(manifest, false), variants, runs));
  return written;
}

}  // namespace fieldslam::apps::sweep
