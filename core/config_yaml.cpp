// The YAML loader of core/config.hpp: fills visited fields from a yaml-cpp tree and reports
// every mistake with file, line and key.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/strings.hpp"

namespace fieldslam::core {

namespace {

std::string Describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  return "a mapping";
}

class YamlLoader : public ConfigVisitor {
 public:
  YamlLoader(YAML::Node root, std::string source, std::vector<ConfigOverride> overrides,
             std::string override_text)
      : source_(std::move(source)),
        overrides_(std::move(overrides)),
        override_text_(std::move(override_text)) {
    stack_.push_back({root, "", {}});
  }

  void Finish() { CheckUnknown(stack_.back()); }
  const std::vector<std::string>& warnings() const { return warnings_; }

  void Field(const char* key, bool& value, const FieldSpec& spec) override {
    YAML::Node n;
    if (!Lookup(key, spec, n)) return;
    try {
      if (!n.IsScalar()) throw YAML::BadConversion(n.Mark());
      value = n.as<bool>();
    } catch (const YAML::Exception&) {
      Fail(n, key, "expected true or false, got " + Describe(n));
    }
  }
  void Field(const char* key, int& value, const FieldSpec& spec) override {
    long long v = value;
    Field(key, v, spec);
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
      YAML::Node n;
      Lookup(key, spec, n);
      Fail(n, key, "value " + std::to_string(v) + " does not fit a 32-bit integer");
    }
    value = static_cast<int>(v);
  }
  void Field(const char* key, long long& value, const FieldSpec& spec) override {
    YAML::Node n;
    if (!Lookup(key, spec, n)) return;
    const auto v = n.IsScalar() ? ParseInt(n.Scalar()) : std::nullopt;
    if (!v) Fail(n, key, "expected an integer, got " + Describe(n));
    CheckRange(n, key, static_cast<double>(*v), spec);
    value = *v;
  }
  void Field(const char* key, double& value, const FieldSpec& spec) override {
    YAML::Node n;
    if (!Lookup(key, spec, n)) return;
    value = ToDouble(n, key, spec);
  }
  void Field(const char* key, std::string& value, const FieldSpec& spec) override {
    YAML::Node n;
    if (!Lookup(key, spec, n)) return;
    if (!n.IsScalar()) Fail(n, key, "expected a string, got " + Describe(n));
    value = n.Scalar();
    CheckChoice(n, key, value, spec);
  }
  void Field(const char* key, std::vector<double>& value, const FieldSpec& spec) override {
    YAML::Node n;
    if (!Lookup(key, spec, n)) return;
    if (!n.IsSequence()) Fail(n, key, "expected a list of numbers, got " + Describe(n));
    std::vector<double> out;
    for (const auto& item : n) out.push_back(ToDouble(item, key, spec));
    value = std::move(out);
  }
  void Field(const char* key, std::vector<std::string>& value, const FieldSpec& spec) override {
    YAML::Node n;
    if (!Lookup(key, spec, n)) return;
    if (!n.IsSequence()) Fail(n, key, "expected a list of strings, got " + Describe(n));
    std::vector<std::string> out;
    for (const auto& item : n) {
      if (!item.IsScalar()) Fail(item, key, "expected a string, got " + Describe(item));
      CheckChoice(item, key, item.Scalar(), spec);
      out.push_back(item.Scalar());
    }
    value = std::move(out);
  }

 protected:
  void BeginSection(const char* key, const char* /*doc*/) override {
    Frame& parent = stack_.back();
    parent.known.emplace_back(key);
    const YAML::Node child = SectionNode(parent, key);
    stack_.push_back({child, PathOf(key), {}});
  }
  void BeginAliasedSection(const char* key, const char* /*doc*/, const char* alias) override {
    Frame& parent = stack_.back();
    parent.known.emplace_back(key);
    parent.known.emplace_back(alias);
    YAML::Node child = SectionNode(parent, key);
    const YAML::Node old = SectionNode(parent, alias);
    if (old.IsMap()) {
      warnings_.push_back(source_ + ": section '" + PathOf(alias) + "' is the old name of '" +
                          PathOf(key) + "'; rename it (the old name is still read)");
      if (!child.IsMap()) {
        child = old;
      } else {
        // Both names (a file with the new one, a --set with the old): one mapping.
        for (const auto& kv : old) {
          const std::string k = kv.first.Scalar();
          if (std::as_const(child)[k].IsDefined())
            Fail(kv.first, k.c_str(),
                 "set under both '" + PathOf(key) + "' and its old name '" + PathOf(alias) + "'");
          child[k] = kv.second;
        }
      }
    }
    stack_.push_back({child, PathOf(key), {}});
  }
  void EndSection() override {
    CheckUnknown(stack_.back());
    stack_.pop_back();
  }
  // A list given in the file replaces the defaults' list; one not given keeps it.
  bool BeginList(const char* key, const FieldSpec& spec, std::size_t* count) override {
    YAML::Node n;
    const bool given = Lookup(key, spec, n);
    if (given && !n.IsSequence())
      Fail(n, key, "expected a list of mappings (- key: value), got " + Describe(n));
    stack_.push_back({given ? n : YAML::Node(), PathOf(key), {}});
    if (given) *count = n.size();
    return given;
  }
  void BeginItem(std::size_t index) override {
    const Frame& list = stack_.back();
    const std::string path = list.path + "[" + std::to_string(index) + "]";
    YAML::Node item = list.node.IsSequence() ? list.node[index] : YAML::Node();
    if (item.IsDefined() && !item.IsNull() && !item.IsMap()) {
      ErrorLocation loc = LocationOfKey(item, path);
      throw Error(ErrorKind::kConfig, loc,
                  "expected a mapping (key: value), got " + Describe(item));
    }
    stack_.push_back({item, path, {}});
  }
  void EndItem() override { EndSection(); }
  void EndList() override { stack_.pop_back(); }

 private:
  struct Frame {
    YAML::Node node;
    std::string path;
    std::vector<std::string> known;
  };

  std::string PathOf(const std::string& key) const {
    const std::string& p = stack_.back().path;
    return p.empty() ? key : p + "." + key;
  }

  /// The mapping under `key` in `parent`; a null node (not a map) when absent or null.
  YAML::Node SectionNode(Frame& parent, const char* key) {
    if (!parent.node.IsMap()) return YAML::Node();
    const YAML::Node found = std::as_const(parent.node)[key];
    if (!found.IsDefined() || found.IsNull()) return YAML::Node();
    if (!found.IsMap()) Fail(found, key, "expected a mapping (a section), got " + Describe(found));
    return found;
  }

  bool Lookup(const char* key, const FieldSpec& spec, YAML::Node& out) {
    Frame& f = stack_.back();
    if (std::find(f.known.begin(), f.known.end(), key) == f.known.end()) f.known.emplace_back(key);
    if (f.node.IsMap()) {
      // The const operator[]: the non-const one adds an (undefined) node for every key a
      // mapping lacks, which is most keys of most files.
      const YAML::Node n = std::as_const(f.node)[key];
      if (n.IsDefined()) {
        if (n.IsNull()) Fail(n, key, "no value given; expected " + Expectation(spec));
        out = n;
        return true;
      }
    }
    if (spec.required) {
      ErrorLocation loc = LocationOf(f.node, key);
      throw Error(ErrorKind::kConfig, loc,
                  "required key is missing; expected " + Expectation(spec));
    }
    return false;
  }

  static std::string Expectation(const FieldSpec& spec) {
    std::string s = spec.doc.empty() ? "a value" : spec.doc;
    if (!spec.unit.empty()) s += " [" + spec.unit + "]";
    return s;
  }

  double ToDouble(const YAML::Node& n, const char* key, const FieldSpec& spec) {
    std::optional<double> v = n.IsScalar() ? ParseDouble(n.Scalar()) : std::nullopt;
    if (!v && n.IsScalar()) {
      // YAML's own spellings of non-finite numbers (.nan, .inf, -.Inf).
      std::string t = n.Scalar();
      std::transform(t.begin(), t.end(), t.begin(),
                     [](unsigned char c) { return std::tolower(c); });
      if (t == ".nan" || t == ".inf" || t == "-.inf" || t == "+.inf") v = std::nan("");
    }
    if (!v) Fail(n, key, "expected a number, got " + Describe(n));
    if (!std::isfinite(*v)) Fail(n, key, "expected a finite number, got " + Describe(n));
    CheckRange(n, key, *v, spec);
    return *v;
  }

  void CheckRange(const YAML::Node& n, const char* key, double v, const FieldSpec& spec) {
    if ((spec.min && v < *spec.min) || (spec.max && v > *spec.max)) {
      std::string range = (spec.min ? FormatDouble(*spec.min) : std::string("-inf")) + " .. " +
                          (spec.max ? FormatDouble(*spec.max) : std::string("inf"));
      Fail(n, key,
           "value " + FormatDouble(v) + " is out of range; expected " + range +
               (spec.unit.empty() ? "" : " " + spec.unit));
    }
  }

  void CheckChoice(const YAML::Node& n, const char* key, const std::string& v,
                   const FieldSpec& spec) {
    if (spec.choices.empty() ||
        std::find(spec.choices.begin(), spec.choices.end(), v) != spec.choices.end()) {
      return;
    }
    std::string msg = "unknown value '" + v + "'; expected one of:";
    for (const auto& c : spec.choices) msg += " " + c;
    const std::string close = ClosestMatch(v, spec.choices);
    if (!close.empty()) msg += "; did you mean '" + close + "'?";
    Fail(n, key, msg);
  }

  void CheckUnknown(const Frame& f) {
    if (!f.node.IsMap()) return;
    for (const auto& kv : f.node) {
      const std::string k = kv.first.Scalar();
      if (std::find(f.known.begin(), f.known.end(), k) != f.known.end()) continue;
      ErrorLocation loc = LocationOfKey(kv.first, f.path.empty() ? k : f.path + "." + k);
      std::string msg = "unknown key";
      msg += f.path.empty() ? " at the top level" : " in section '" + f.path + "'";
      const std::string close = ClosestMatch(k, f.known);
      if (!close.empty()) {
        msg += "; did you mean '" + close + "'?";
      } else {
        msg += "; known keys:";
        for (const auto& c : f.known) msg += " " + c;
      }
      throw Error(ErrorKind::kConfig, loc, msg);
    }
  }

  ErrorLocation LocationOfKey(const YAML::Node& node, const std::string& path) const {
    ErrorLocation loc;
    loc.key = path;
    // A value an override set (the key or a section above it) has the mark of the override's
    // own text (1:1): name the override, the last one of a key winning as in ApplyOverrides.
    for (auto o = overrides_.rbegin(); o != overrides_.rend(); ++o) {
      if (path == o->key || path.rfind(o->key + ".", 0) == 0 || path.rfind(o->key + "[", 0) == 0) {
        loc.file = "--set " + o->key + "=" + o->value;
        return loc;
      }
    }
    const YAML::Mark m = node.Mark();
    if (!m.is_null() && m.line >= 0) {
      loc.file = source_;
      loc.line = m.line + 1;
      loc.column = m.column + 1;
      return loc;
    }
    // A node without a mark is a section an override made: name the override.
    for (auto o = overrides_.rbegin(); o != overrides_.rend(); ++o) {
      if (o->key.rfind(path + ".", 0) == 0) {
        loc.file = "--set " + o->key + "=" + o->value;
        return loc;
      }
    }
    loc.file = override_text_.empty() ? source_ : source_ + " or --set";
    return loc;
  }

  ErrorLocation LocationOf(const YAML::Node& node, const std::string& key) const {
    return LocationOfKey(node, PathOf(key));
  }

  [[noreturn]] void Fail(const YAML::Node& n, const std::string& key, const std::string& msg) {
    throw Error(ErrorKind::kConfig, LocationOf(n, key), msg);
  }

  std::vector<Frame> stack_;
  std::vector<std::string> warnings_;
  std::string source_;
  std::vector<ConfigOverride> overrides_;
  std::string override_text_;
};

[[noreturn]] void ThrowParse(const std::string& source, const YAML::Exception& e) {
  ErrorLocation loc;
  loc.file = source;
  if (!e.mark.is_null()) {
    loc.line = e.mark.line + 1;
    loc.column = e.mark.column + 1;
  }
  throw Error(ErrorKind::kConfig, loc, "not valid YAML: " + e.msg);
}

void ApplyOverrides(YAML::Node& root, const std::vector<ConfigOverride>& overrides) {
  for (const auto& o : overrides) {
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::Exception& e) {
      ThrowParse("--set " + o.key + "=" + o.value, e);
    }
    const auto parts = Split(o.key, ".", false);
    YAML::Node cur = root;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const std::string part(parts[i]);
      if (part.empty() || !(cur.IsMap() || cur.IsNull() || !cur.IsDefined())) {
        ErrorLocation loc;
        loc.file = "--set " + o.key + "=" + o.value;
        throw Error(ErrorKind::kConfig, loc,
                    "cannot set '" + o.key + "': '" + part + "' is not inside a section");
      }
      if (i + 1 == parts.size()) {
        cur[part] = value;
      } else {
        YAML::Node next = cur[part];
        if (!next.IsDefined() || next.IsNull()) {
          cur[part] = YAML::Node(YAML::NodeType::Map);
          next = cur[part];
        }
        cur.reset(next);
      }
    }
  }
}

std::vector<std::string> LoadTree(YAML::Node root, const std::string& source,
                                  const std::vector<ConfigOverride>& overrides,
                                  const VisitFn& visit, bool check_top_level = true) {
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) {
    ErrorLocation loc;
    loc.file = source;
    throw Error(ErrorKind::kConfig, loc, "expected a mapping of sections at the top level");
  }
  std::string text;
  for (const auto& o : overrides) text += o.key + "=" + o.value + " ";
  ApplyOverrides(root, overrides);
  YamlLoader loader(root, source, overrides, text);
  visit(loader);
  if (check_top_level) loader.Finish();
  return loader.warnings();
}

YAML::Node LoadFileTree(const std::string& path) {
  std::ifstream in(path);
  if (!in) ThrowNotFound(path, "cannot open the config file");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return YAML::Load(ss.str());
  } catch (const YAML::Exception& e) {
    ThrowParse(path, e);
  }
}

/// Visits one named section of the root (for LoadYamlSection).
struct SectionOnly {
  std::string name;
  const VisitFn& visit;
  void Visit(ConfigVisitor& v) { visit(v); }
};

}  // namespace

std::vector<std::string> LoadYamlFile(const std::string& path,
                                      const std::vector<ConfigOverride>& overrides,
                                      const VisitFn& visit) {
  return LoadTree(LoadFileTree(path), path, overrides, visit);
}

std::vector<std::string> LoadYamlSection(const std::string& path, const std::string& section,
                                         const std::vector<ConfigOverride>& overrides,
                                         const VisitFn& visit,
                                         const std::string& deprecated_alias) {
  std::vector<ConfigOverride> mine;
  for (const auto& o : overrides) {
    if (o.key.rfind(section + ".", 0) == 0 ||
        (!deprecated_alias.empty() && o.key.rfind(deprecated_alias + ".", 0) == 0))
      mine.push_back(o);
  }
  SectionOnly only{section, visit};
  return LoadTree(
      LoadFileTree(path), path, mine,
      [&only, &deprecated_alias](ConfigVisitor& v) {
        v.Section(only.name.c_str(), only, "", deprecated_alias.c_str());
      },
      false);
}

ErrorLocation LocateKey(const std::string& path, const std::vector<ConfigOverride>& overrides,
                        const std::string& key, std::optional<std::size_t> item) {
  ErrorLocation loc;
  loc.key = key;
  for (auto o = overrides.rbegin(); o != overrides.rend(); ++o) {
    if (key == o->key || key.rfind(o->key + ".", 0) == 0) {
      loc.file = "--set " + o->key + "=" + o->value;
      return loc;
    }
  }
  loc.file = path;
  YAML::Node node = LoadFileTree(path);
  for (const auto& part : Split(key, ".", false)) {
    if (!node.IsMap()) return loc;
    node.reset(node[std::string(part)]);
    if (!node.IsDefined()) return loc;
  }
  if (item && node.IsSequence() && *item < node.size()) node.reset(node[*item]);
  const YAML::Mark m = node.Mark();
  if (!m.is_null() && m.line >= 0) {
    loc.line = m.line + 1;
    loc.column = m.column + 1;
  }
  return loc;
}

std::vector<std::string> LoadYamlText(const std::string& text, const std::string& source_name,
                                      const std::vector<ConfigOverride>& overrides,
                                      const VisitFn& visit) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    ThrowParse(source_name, e);
  }
  return LoadTree(root, source_name, overrides, visit);
}

SectionLoadFn FileSectionLoader(std::string path, std::vector<ConfigOverride> overrides,
                                const std::vector<SectionSpec>& specs) {
  std::map<std::string, std::string> aliases;
  for (const auto& s : specs) aliases[s.name] = s.deprecated_alias;
  return [path = std::move(path), overrides = std::move(overrides), aliases = std::move(aliases)](
             const std::string& section, const VisitFn& visit) {
    const auto it = aliases.find(section);
    LoadYamlSection(path, section, overrides, visit, it == aliases.end() ? "" : it->second);
  };
}

}  // namespace fieldslam::core
