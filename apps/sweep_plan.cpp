// The sweep plan: parsing with the plan's lines, and every key, value and dataset checked
// against the config schema and the readers before any run starts.
#include "apps/sweep_plan.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <set>

#include "apps/app_config.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "io/dataset.hpp"
#include "sim/sim_options.hpp"

namespace fieldslam::apps::sweep {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& plan, const YAML::Node& at, const std::string& message,
                       core::ErrorKind kind = core::ErrorKind::kConfig) {
  core::ErrorLocation loc;
  loc.file = plan;
  if (at.IsDefined() && at.Mark().line >= 0) loc.line = at.Mark().line + 1;
  throw core::Error(kind, loc, message);
}

std::string Scalar(const std::string& plan, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) Fail(plan, n, what + " must be a single value");
  return n.Scalar();
}

// A value as YAML text for --set, read as YAML again there: flow style keeps lists on one
// line, and a quoted scalar stays quoted ("null", "#1", "" are strings).
std::string ValueText(const YAML::Node& n) {
  if (n.IsScalar() && n.Tag() != "!") return n.Scalar();
  YAML::Emitter e;
  if (n.IsScalar()) e << YAML::DoubleQuoted;
  e << YAML::Flow << n;
  return e.c_str();
}

// One line per run in the job lists: no value or path may hold a line break.
void OneLine(const std::string& plan, const YAML::Node& at, const std::string& text) {
  if (text.find_first_of("\n\r") != std::string::npos)
    Fail(plan, at, "a value or path with a line break cannot go into a command line");
}

std::string PathFrom(const std::string& plan, const std::string& path) {
  if (path.find_first_of("\n\r") != std::string::npos) {
    core::ErrorLocation at;
    at.file = plan;
    throw core::Error(core::ErrorKind::kConfig, at, "a path with a line break: '" + path + "'");
  }
  const fs::path p(path);
  return (p.is_absolute() ? p : fs::path(plan).parent_path() / p).lexically_normal().string();
}

std::vector<std::string> Strings(const std::string& plan, const YAML::Node& n,
                                 const std::string& what) {
  std::vector<std::string> out;
  if (!n.IsDefined() || n.IsNull()) return out;
  if (!n.IsSequence()) Fail(plan, n, what + " must be a list of key=value");
  for (const YAML::Node& s : n) {
    const std::string text = Scalar(plan, s, what + "'s items");
    if (text.find('=') == std::string::npos)
      Fail(plan, s, what + ": '" + text + "' is not key=value");
    out.push_back(text);
  }
  return out;
}

// Loads the base config with `overrides` strictly (every section); a mistake names `at`.
void CheckOverrides(const Plan& p, const std::vector<std::string>& overrides,
                    const YAML::Node& at) {
  try {
    std::vector<core::ConfigOverride> parsed;
    for (const std::string& o : overrides) parsed.push_back(core::ParseOverride(o));
    AppConfig config;
    core::LoadYamlFile(p.base_config, parsed, core::VisitOf(config));
  } catch (const core::Error& e) {
    // The key and the message; the plan's line replaces the base config's location.
    const std::string key = e.location().key;
    Fail(p.file, at,
         (key.empty() || e.message().find(key) != std::string::npos ? "" : "'" + key + "': ") +
             e.message());
  }
}

void ReadDatasets(Plan& p, const YAML::Node& list) {
  if (!list.IsSequence() || list.size() == 0) Fail(p.file, list, "datasets: a non-empty list");
  std::set<std::string> names;
  for (const YAML::Node& d : list) {
    if (!d.IsMap()) Fail(p.file, d, "a dataset is a map with name and path (or simulate)");
    for (const auto& kv : d) {
      const std::string key = kv.first.Scalar();
      if (key != "name" && key != "path" && key != "simulate" && key != "ground_truth" &&
          key != "set" && key != "simulate_set")
        Fail(p.file, kv.first,
             "unknown dataset key '" + key +
                 "' (name, path, simulate, ground_truth, set, simulate_set)");
    }
    PlanDataset ds;
    ds.line = d.Mark().line + 1;
    if (!d["name"]) Fail(p.file, d, "a dataset needs a name");
    ds.name = Scalar(p.file, d["name"], "name");
    if (ds.name.empty() || ds.name[0] == '.' ||
        ds.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRS"
                                  "TUVWXYZ0123456789_.-") != std::string::npos)
      Fail(p.file, d["name"],
           "dataset name '" + ds.name + "': letters, digits, _ . - only, not starting with .");
    if (!names.insert(ds.name).second)
      Fail(p.file, d["name"], "dataset name '" + ds.name + "' given twice");
    if (static_cast<bool>(d["path"]) == static_cast<bool>(d["simulate"]))
      Fail(p.file, d, "dataset '" + ds.name + "': give either path or simulate");
    ds.set = Strings(p.file, d["set"], "set");
    ds.simulate_set = Strings(p.file, d["simulate_set"], "simulate_set");
    for (const std::string& o : ds.simulate_set)
      if (o.rfind("sim.", 0) != 0)
        Fail(p.file, d["simulate_set"],
             "simulate_set: '" + o + "' is not a sim.* key (fieldslam simulate reads only sim)");
    if (p.repeats > 1)
      for (const std::string& o : ds.simulate_set)
        if (o.rfind("sim.seed=", 0) == 0)
          Fail(p.file, d["simulate_set"],
               "simulate_set sets sim.seed, which repeats > 1 sets to 1..repeats");
    if (d["path"]) {
      ds.path = PathFrom(p.file, Scalar(p.file, d["path"], "path"));
      try {
        std::vector<core::ConfigOverride> o;
        for (const std::string& x : ds.set) o.push_back(core::ParseOverride(x));
        io::DetectDatasetFormat(
            ds.path, core::LoadConfigSection<io::DatasetOptions>(p.base_config, "dataset", o));
      } catch (const core::Error& e) {
        Fail(p.file, d["path"], "dataset '" + ds.name + "': " + e.what());
      }
    } else {
      ds.simulate = PathFrom(p.file, Scalar(p.file, d["simulate"], "simulate"));
      try {
        std::vector<core::ConfigOverride> o;
        for (const std::string& s : ds.simulate_set) o.push_back(core::ParseOverride(s));
        core::LoadConfigSection<sim::SimOptions>(ds.simulate, "sim", o);
      } catch (const core::Error& e) {
        Fail(p.file, d["simulate"], "dataset '" + ds.name + "': " + e.what());
      }
    }
    if (d["ground_truth"]) {
      ds.ground_truth = PathFrom(p.file, Scalar(p.file, d["ground_truth"], "ground_truth"));
      if (!fs::is_regular_file(ds.ground_truth))
        Fail(p.file, d["ground_truth"],
             "dataset '" + ds.name + "': ground truth '" + ds.ground_truth + "' does not exist",
             core::ErrorKind::kNotFound);
    }
    CheckOverrides(p, ds.set, d["set"] ? d["set"] : d);
    p.datasets.push_back(ds);
  }
}

// The grid's product (last key fastest), each point checked.
void ReadGrid(Plan& p, const YAML::Node& grid) {
  if (!grid.IsMap() || grid.size() == 0) Fail(p.file, grid, "grid: a map of key: [values]");
  std::vector<std::pair<std::string, std::vector<YAML::Node>>> axes;
  for (const auto& kv : grid) {
    const std::string key = kv.first.Scalar();
    if (!kv.second.IsSequence() || kv.second.size() == 0)
      Fail(p.file, kv.second, "grid key '" + key + "': a non-empty list of values");
    if (std::find(p.varied_keys.begin(), p.varied_keys.end(), key) != p.varied_keys.end())
      Fail(p.file, kv.first, "grid key '" + key + "' given twice");
    std::vector<YAML::Node> values(kv.second.begin(), kv.second.end());
    for (const YAML::Node& v : values) {
      OneLine(p.file, v, ValueText(v));
      CheckOverrides(p, {key + "=" + ValueText(v)}, v);
    }
    p.varied_keys.push_back(key);
    axes.emplace_back(key, values);
  }
  std::vector<std::size_t> at(axes.size(), 0);
  for (;;) {
    PlanVariant v;
    for (std::size_t i = 0; i < axes.size(); ++i)
      v.values.emplace_back(axes[i].first, ValueText(axes[i].second[at[i]]));
    p.variants.push_back(v);
    std::size_t i = axes.size();
    while (i > 0 && ++at[i - 1] == axes[i - 1].second.size()) at[--i] = 0;
    if (i == 0) break;
  }
}

void ReadVariants(Plan& p, const YAML::Node& list) {
  if (!list.IsSequence() || list.size() == 0)
    Fail(p.file, list, "variants: a non-empty list of {key: value} maps");
  for (const YAML::Node& item : list) {
    if (!item.IsMap()) Fail(p.file, item, "a variant is a map of key: value");
    PlanVariant v;
    std::vector<std::string> overrides;
    for (const auto& kv : item) {
      const std::string key = kv.first.Scalar();
      OneLine(p.file, kv.second, ValueText(kv.second));
      v.values.emplace_back(key, ValueText(kv.second));
      overrides.push_back(key + "=" + ValueText(kv.second));
      if (std::find(p.varied_keys.begin(), p.varied_keys.end(), key) == p.varied_keys.end())
        p.varied_keys.push_back(key);
    }
    CheckOverrides(p, overrides, item);
    p.variants.push_back(v);
  }
}

int Int(const std::string& plan, const YAML::Node& n, const std::string& what, int lo, int hi) {
  try {
    const int v = n.as<int>();
    if (v < lo || v > hi)
      Fail(plan, n, what + " must be in " + std::to_string(lo) + " .. " + std::to_string(hi));
    return v;
  } catch (const YAML::BadConversion&) {
    Fail(plan, n, what + " must be an integer");
  }
}

}  // namespace

std::vector<std::string> ThreadOverrides(int threads) {
  if (threads <= 0) return {};
  const std::string n = std::to_string(threads);
  return {"backend.num_threads=" + n, "lidar.num_threads=" + n, "visual.opencv_threads=" + n};
}

Plan ReadPlan(const std::string& path) {
  if (!fs::is_regular_file(path)) {
    core::ErrorLocation at;
    at.file = path;
    throw core::Error(core::ErrorKind::kNotFound, at, "no such plan file");
  }
  Plan p;
  p.file = fs::absolute(path).lexically_normal().string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    core::ErrorLocation at;
    at.file = path;
    at.line = e.mark.line + 1;
    throw core::Error(core::ErrorKind::kConfig, at, "not YAML: " + e.msg);
  }
  if (!root.IsMap()) Fail(p.file, root, "a plan is a map (base_config, datasets, grid, ...)");
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (key != "base_config" && key != "datasets" && key != "grid" && key != "variants" &&
        key != "repeats" && key != "threads")
      Fail(p.file, kv.first,
           "unknown plan key '" + key +
               "' (base_config, datasets, grid, variants, repeats, threads)");
  }
  if (!root["base_config"]) Fail(p.file, root, "no base_config");
  p.base_config = PathFrom(p.file, Scalar(p.file, root["base_config"], "base_config"));
  if (!fs::is_regular_file(p.base_config))
    Fail(p.file, root["base_config"], "base_config '" + p.base_config + "' does not exist",
         core::ErrorKind::kNotFound);
  if (root["repeats"]) p.repeats = Int(p.file, root["repeats"], "repeats", 1, 1000);
  if (root["threads"]) p.threads = Int(p.file, root["threads"], "threads", 0, 256);
  CheckOverrides(p, ThreadOverrides(p.threads), root["threads"] ? root["threads"] : root);
  if (!root["datasets"]) Fail(p.file, root, "no datasets");
  ReadDatasets(p, root["datasets"]);
  if (root["grid"] && root["variants"]) Fail(p.file, root["variants"], "give grid or variants");
  if (root["grid"]) ReadGrid(p, root["grid"]);
  if (root["variants"]) ReadVariants(p, root["variants"]);
  if (p.variants.empty()) p.variants.push_back({});  // the base config alone
  return p;
}

}  // namespace fieldslam::apps::sweep
