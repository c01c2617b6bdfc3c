#pragma once
/// Typed configuration: Options structs describe their fields once, through Visit(), and the
/// same description drives loading YAML (keys equal field names), validation with file:line
/// errors and typo suggestions, `--set key=value` overrides, writing the resolved config and
/// listing every option with its default, unit and doc.
///
/// An Options struct looks like
///
///   struct ScanOptions {
///     double max_range_m = 100.0;
///     void Visit(core::ConfigVisitor& v) {
///       v.Field("max_range_m", max_range_m, core::Spec("m", "points farther are dropped")
///                                               .Min(0.0));
///     }
///   };
///
/// and a parent visits it with v.Section("scan", scan, "what the section is for").

#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace fieldslam::core {

/// How a field is documented and validated.
struct FieldSpec {
  std::string unit;                  ///< Unit ("m", "Hz", "" for none).
  std::string doc;                   ///< One-line description.
  std::optional<double> min;         ///< Inclusive lower bound of a number.
  std::optional<double> max;         ///< Inclusive upper bound of a number.
  std::vector<std::string> choices;  ///< Allowed values of a string field (empty: any).
  bool required = false;             ///< The key must be given in the file.

  FieldSpec& Min(double v) {
    min = v;
    return *this;
  }
  FieldSpec& Max(double v) {
    max = v;
    return *this;
  }
  FieldSpec& Range(double lo, double hi) {
    min = lo;
    max = hi;
    return *this;
  }
  FieldSpec& Choices(std::vector<std::string> c) {
    choices = std::move(c);
    return *this;
  }
  FieldSpec& Required() {
    required = true;
    return *this;
  }
};

/// Starts a FieldSpec with a unit and a doc line.
inline FieldSpec Spec(std::string unit, std::string doc) {
  FieldSpec s;
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  return s;
}

/// Walks the fields of an Options struct. Each visitor (loader, writer, lister) implements it.
class ConfigVisitor {
 public:
  virtual ~ConfigVisitor() = default;
  virtual void Field(const char* key, bool& value, const FieldSpec& spec) = 0;
  virtual void Field(const char* key, int& value, const FieldSpec& spec) = 0;
  virtual void Field(const char* key, long long& value, const FieldSpec& spec) = 0;
  virtual void Field(const char* key, double& value, const FieldSpec& spec) = 0;
  virtual void Field(const char* key, std::string& value, const FieldSpec& spec) = 0;
  virtual void Field(const char* key, std::vector<double>& value, const FieldSpec& spec) = 0;
  virtual void Field(const char* key, std::vector<std::string>& value, const FieldSpec& spec) = 0;

  /// Visits a nested Options struct under `key`; a loader also accepts the section under
  /// `deprecated_alias` (an older name), with a warning.
  template <class T>
  void Section(const char* key, T& section, const char* doc,
               const char* deprecated_alias = nullptr) {
    if (deprecated_alias != nullptr && *deprecated_alias != '\0') {
      BeginAliasedSection(key, doc, deprecated_alias);
    } else {
      BeginSection(key, doc);
    }
    section.Visit(*this);
    EndSection();
  }

  /// Visits a list of Options structs under `key` (a YAML sequence of mappings, each item's
  /// keys its fields). A loader replaces the list with the file's items (each from T's
  /// defaults); a lister visits one default item as `key[]` to document the item's fields.
  template <class T>
  void List(const char* key, std::vector<T>& items, const FieldSpec& spec) {
    std::size_t n = items.size();
    if (BeginList(key, spec, &n)) items.assign(n, T{});
    for (std::size_t i = 0; i < n && i < items.size(); ++i) {
      BeginItem(i);
      items[i].Visit(*this);
      EndItem();
    }
    if (VisitsItemSchema()) {
      T schema;
      BeginItem(kSchemaItem);
      schema.Visit(*this);
      EndItem();
    }
    EndList();
  }

 protected:
  /// The index BeginItem gets for the default item a lister documents.
  static constexpr std::size_t kSchemaItem = std::numeric_limits<std::size_t>::max();
  /// Starts the list `key` holding `*count` items; may change the count. True: the items are
  /// to be replaced by `*count` default items before they are visited (a loader).
  virtual bool BeginList(const char* key, const FieldSpec& spec, std::size_t* count) = 0;
  virtual void BeginItem(std::size_t index) = 0;
  virtual void EndItem() = 0;
  virtual void EndList() = 0;
  /// Listers document a list's item fields through one default item.
  virtual bool VisitsItemSchema() const { return false; }
  virtual void BeginSection(const char* key, const char* doc) = 0;
  /// Only loaders look at the alias.
  virtual void BeginAliasedSection(const char* key, const char* doc, const char* alias) {
    (void)alias;
    BeginSection(key, doc);
  }
  virtual void EndSection() = 0;
};

/// The Options struct of one top-level section, type-erased (a registry's component sections).
class SectionOptions {
 public:
  virtual ~SectionOptions() = default;
  virtual void Visit(ConfigVisitor& v) = 0;
};

/// SectionOptions holding a T.
template <class T>
class SectionOptionsOf : public SectionOptions {
 public:
  T value;
  void Visit(ConfigVisitor& v) override { value.Visit(v); }
};

/// A top-level section a component reads: what a registry declares for the root config
/// (listing the defaults, strict checks, the resolved config of a run).
struct SectionSpec {
  std::string name;              ///< YAML key of the section.
  std::string doc;               ///< One line for the config reference.
  std::string deprecated_alias;  ///< An older name still accepted with a warning, or empty.
  std::function<std::unique_ptr<SectionOptions>()> make_defaults;  ///< A default Options.

  template <class T>
  static SectionSpec Of(std::string name, std::string doc, std::string deprecated_alias = "") {
    return SectionSpec{std::move(name), std::move(doc), std::move(deprecated_alias),
                       [] { return std::make_unique<SectionOptionsOf<T>>(); }};
  }
};

/// A type-erased Visit of a root Options struct.
using VisitFn = std::function<void(ConfigVisitor&)>;

/// One `key.path=value` override from the command line.
struct ConfigOverride {
  std::string key;    ///< Dotted key path, e.g. "dataset.kitti.scan_rate_hz".
  std::string value;  ///< YAML text of the value, e.g. "0.5", "[1, 2]", "true".
};

/// Parses "a.b.c=value"; throws a kConfig Error naming the text when there is no '=' or key.
ConfigOverride ParseOverride(const std::string& text);

/// Fills the fields visited by `visit` from a YAML file and then the overrides. Unknown keys,
/// wrong types, out-of-range values and missing required keys throw a kConfig Error naming the
/// file, line and key, what was expected, and the closest known key for a typo.
/// Returns the warnings of the load (a section under its deprecated name), for the caller to
/// log.
std::vector<std::string> LoadYamlFile(const std::string& path,
                                      const std::vector<ConfigOverride>& overrides,
                                      const VisitFn& visit);
/// The same from YAML text; `source_name` stands for the file in messages.
std::vector<std::string> LoadYamlText(const std::string& text, const std::string& source_name,
                                      const std::vector<ConfigOverride>& overrides,
                                      const VisitFn& visit);
/// Fills only the top-level section `section` of a file (its other sections belong to other
/// components and are not checked); overrides outside the section are ignored. A missing
/// section leaves the defaults. The section may also be under `deprecated_alias`.
std::vector<std::string> LoadYamlSection(const std::string& path, const std::string& section,
                                         const std::vector<ConfigOverride>& overrides,
                                         const VisitFn& visit,
                                         const std::string& deprecated_alias = "");

/// Loads one section by name: what registries hand their components' factories.
using SectionLoadFn = std::function<void(const std::string& section, const VisitFn& visit)>;
/// A SectionLoadFn reading `path` with `overrides`, knowing the deprecated names of `specs`.
SectionLoadFn FileSectionLoader(std::string path, std::vector<ConfigOverride> overrides,
                                const std::vector<SectionSpec>& specs);

/// Where `key` (dotted path) of a config file is set, for errors found after loading (e.g. an
/// unknown frontend name): "--set KEY=VALUE" when an override sets it or a section above it,
/// else the file's line and column of its value, or of its `item`-th list item; the file alone
/// when it does not have the key. Throws like LoadYamlFile for a missing or malformed file.
ErrorLocation LocateKey(const std::string& path, const std::vector<ConfigOverride>& overrides,
                        const std::string& key, std::optional<std::size_t> item = std::nullopt);

/// Checks the current values against their specs (ranges, choices); throws kConfig.
void ValidateConfig(const VisitFn& visit, const std::string& source_name);

/// The resolved configuration as YAML, each key preceded by its doc and unit as a comment.
std::string WriteYaml(const VisitFn& visit, const std::string& header_comment = "");

/// One option as listed by `fieldslam config --defaults`.
struct OptionInfo {
  std::string key;            ///< Dotted path.
  std::string type;           ///< "bool", "int", "double", "string", "list of double", ...
  std::string default_value;  ///< Current (default) value as YAML text.
  FieldSpec spec;             ///< Unit, doc, bounds, choices.
};
/// Every option, in visiting order.
std::vector<OptionInfo> ListOptions(const VisitFn& visit);
/// ListOptions as an aligned, human-readable table.
std::string DescribeOptions(const VisitFn& visit);

/// Convenience: a default-constructed T loaded from a file with overrides.
template <class T>
T LoadConfigFile(const std::string& path, const std::vector<ConfigOverride>& overrides = {}) {
  T options;
  LoadYamlFile(path, overrides, [&options](ConfigVisitor& v) { options.Visit(v); });
  return options;
}

/// Convenience: one section of a file as a default-constructed T with overrides.
template <class T>
T LoadConfigSection(const std::string& path, const std::string& section,
                    const std::vector<ConfigOverride>& overrides = {}) {
  T options;
  LoadYamlSection(path, section, overrides, [&options](ConfigVisitor& v) { options.Visit(v); });
  return options;
}

/// Convenience: T's defaults with overrides applied (no file).
template <class T>
T LoadConfigDefaults(const std::vector<ConfigOverride>& overrides = {}) {
  T options;
  LoadYamlText("{}", "defaults", overrides, [&options](ConfigVisitor& v) { options.Visit(v); });
  return options;
}

/// Convenience: a VisitFn bound to an Options object.
template <class T>
VisitFn VisitOf(T& options) {
  return [&options](ConfigVisitor& v) { options.Visit(v); };
}

}  // namespace fieldslam::core
