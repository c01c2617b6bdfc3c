#pragma once
/// The root options the config targets load: the real `dataset:` section of io/ (the one root
/// section reachable from core/ and io/; the app's root lives in apps/) beside a section that
/// visits every field type, bounds, choices, a list with a required key and an aliased section.

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "io/dataset.hpp"

namespace fieldslam::fuzz {

/// An item of a list; `name` is required.
struct FuzzItem {
  std::string name;
  double weight = 1.0;
  std::vector<double> xyz = {0.0, 0.0, 0.0};
  void Visit(core::ConfigVisitor& v) {
    v.Field("name", name, core::Spec("", "item name").Required());
    v.Field("weight", weight, core::Spec("", "item weight").Range(0.0, 10.0));
    v.Field("xyz", xyz, core::Spec("m", "item position"));
  }
};

/// A section nested one level deeper.
struct FuzzInner {
  int level = 1;
  std::string mode = "fast";
  void Visit(core::ConfigVisitor& v) {
    v.Field("level", level, core::Spec("", "nesting level").Range(-5.0, 5.0));
    v.Field("mode", mode, core::Spec("", "mode").Choices({"fast", "slow", "off"}));
  }
};

/// Every field type the visitor knows.
struct FuzzSection {
  bool flag = false;
  int count = 3;
  long long stamp_ns = 0;
  double rate_hz = 10.0;
  std::string label = "x";
  std::vector<double> offsets = {0.0, 0.5};
  std::vector<std::string> names = {"a"};
  std::vector<FuzzItem> items;
  FuzzInner inner;
  void Visit(core::ConfigVisitor& v) {
    v.Field("flag", flag, core::Spec("", "a switch"));
    v.Field("count", count, core::Spec("", "a count").Min(0.0));
    v.Field("stamp_ns", stamp_ns, core::Spec("ns", "a stamp"));
    v.Field("rate_hz", rate_hz, core::Spec("Hz", "a rate").Range(0.01, 1000.0));
    v.Field("label", label, core::Spec("", "free text"));
    v.Field("offsets", offsets, core::Spec("s", "numbers"));
    v.Field("names", names, core::Spec("", "words"));
    v.List("items", items, core::Spec("", "a list of items"));
    v.Section("inner", inner, "a nested section", "old_inner");
  }
};

/// The root: dataset (io/dataset.hpp), fuzz, and fuzz again under a renamed key.
struct FuzzRoot {
  io::DatasetOptions dataset;
  FuzzSection fuzz;
  FuzzInner renamed;
  void Visit(core::ConfigVisitor& v) {
    v.Section("dataset", dataset, "dataset readers");
    v.Section("fuzz", fuzz, "every field type");
    v.Section("renamed", renamed, "a section with an older name", "old_name");
  }
};

/// Loads `root` from YAML text with overrides, then checks that the resolved config it writes
/// loads back to the same config (the run writes it beside its outputs for re-runs).
inline void LoadAndRoundTrip(const std::string& text,
                             const std::vector<core::ConfigOverride>& overrides,
                             bool round_trip = true) {
  FuzzRoot root;
  core::LoadYamlText(text, "fuzz.yaml", overrides, core::VisitOf(root));
  core::ValidateConfig(core::VisitOf(root), "fuzz.yaml");
  const std::string written = core::WriteYaml(core::VisitOf(root));
  if (!round_trip) return;
  FuzzRoot again;
  try {
    core::LoadYamlText(written, "resolved.yaml", {}, core::VisitOf(again));
  } catch (const core::Error&) {
    std::abort();  // The resolved config of a valid config must load.
  }
  if (core::WriteYaml(core::VisitOf(again)) != written) std::abort();
  if (std::getenv("FIELDSLAM_FUZZ_VERBOSE") != nullptr)
    std::fprintf(stderr, "loaded:\n%s", written.c_str());
}

}  // namespace fieldslam::fuzz
