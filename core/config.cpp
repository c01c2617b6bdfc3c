#include "core/config.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/strings.hpp"

namespace fieldslam::core {

namespace {

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string ToYaml(bool v) { return v ? "true" : "false"; }
std::string ToYaml(int v) { return std::to_string(v); }
std::string ToYaml(long long v) { return std::to_string(v); }
std::string ToYaml(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  std::string s = FormatDouble(v);
  // Keep doubles recognizable as such when read back ("1" -> "1.0").
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}
std::string ToYaml(const std::string& v) { return Quote(v); }
std::string ToYaml(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + ToYaml(v[i]);
  return out + "]";
}
std::string ToYaml(const std::vector<std::string>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Quote(v[i]);
  return out + "]";
}

std::string DocLine(const FieldSpec& spec) {
  std::string line = spec.doc;
  if (!spec.unit.empty()) line += " [" + spec.unit + "]";
  if (spec.min || spec.max) {
    line += " (range " + (spec.min ? FormatDouble(*spec.min) : std::string("-inf")) + " .. " +
            (spec.max ? FormatDouble(*spec.max) : std::string("inf")) + ")";
  }
  if (!spec.choices.empty()) {
    line += " (one of:";
    for (const auto& c : spec.choices) line += " " + c;
    line += ")";
  }
  if (spec.required) line += " (required)";
  return line;
}

/// Base for visitors that only read values and need the dotted path.
class PathVisitor : public ConfigVisitor {
 protected:
  std::string PathOf(const char* key) const {
    return prefix_.empty() ? std::string(key) : prefix_ + "." + key;
  }
  void BeginSection(const char* key, const char* doc) override {
    stack_.push_back(prefix_);
    prefix_ = PathOf(key);
    OnSection(prefix_, doc, stack_.size());
  }
  void EndSection() override {
    prefix_ = stack_.back();
    stack_.pop_back();
  }
  bool BeginList(const char* key, const FieldSpec& spec, std::size_t* count) override {
    stack_.push_back(prefix_);
    prefix_ = PathOf(key);
    OnList(prefix_, spec, count);
    return false;
  }
  void BeginItem(std::size_t index) override {
    stack_.push_back(prefix_);
    prefix_ += index == kSchemaItem ? std::string("[]") : "[" + std::to_string(index) + "]";
    OnItem();
  }
  void EndItem() override { EndSection(); }
  void EndList() override { EndSection(); }
  virtual void OnSection(const std::string& /*path*/, const char* /*doc*/, std::size_t /*depth*/) {}
  virtual void OnList(const std::string& /*path*/, const FieldSpec& /*spec*/,
                      std::size_t* /*count*/) {}
  virtual void OnItem() {}
  std::size_t depth() const { return stack_.size(); }

 private:
  std::string prefix_;
  std::vector<std::string> stack_;
};

class YamlWriter : public PathVisitor {
 public:
  std::string str() const { return out_.str(); }

  void Field(const char* k, bool& v, const FieldSpec& s) override { Put(k, ToYaml(v), s); }
  void Field(const char* k, int& v, const FieldSpec& s) override { Put(k, ToYaml(v), s); }
  void Field(const char* k, long long& v, const FieldSpec& s) override { Put(k, ToYaml(v), s); }
  void Field(const char* k, double& v, const FieldSpec& s) override { Put(k, ToYaml(v), s); }
  void Field(const char* k, std::string& v, const FieldSpec& s) override { Put(k, ToYaml(v), s); }
  void Field(const char* k, std::vector<double>& v, const FieldSpec& s) override {
    Put(k, ToYaml(v), s);
  }
  void Field(const char* k, std::vector<std::string>& v, const FieldSpec& s) override {
    Put(k, ToYaml(v), s);
  }

 protected:
  void OnSection(const std::string& path, const char* doc, std::size_t d) override {
    const std::string indent(2 * (d - 1), ' ');
    const std::string name = path.substr(path.find_last_of('.') + 1);
    if (doc != nullptr && *doc != '\0') out_ << indent << "# " << doc << "\n";
    out_ << indent << name << ":\n";
  }
  // A list as a block sequence: `key:` then `-` per item, its fields indented below it.
  void OnList(const std::string& path, const FieldSpec& spec, std::size_t* count) override {
    const std::string indent(2 * (depth() - 1), ' ');
    out_ << indent << "# " << DocLine(spec) << "\n"
         << indent << path.substr(path.find_last_of('.') + 1) << ":" << (*count == 0 ? " []" : "")
         << "\n";
  }
  void OnItem() override { out_ << std::string(2 * (depth() - 1), ' ') << "-\n"; }

 private:
  void Put(const char* key, const std::string& value, const FieldSpec& spec) {
    const std::string indent(2 * depth(), ' ');
    out_ << indent << "# " << DocLine(spec) << "\n" << indent << key << ": " << value << "\n";
  }
  std::ostringstream out_;
};

class OptionLister : public PathVisitor {
 public:
  std::vector<OptionInfo> options;
  void Field(const char* k, bool& v, const FieldSpec& s) override { Add(k, "bool", ToYaml(v), s); }
  void Field(const char* k, int& v, const FieldSpec& s) override { Add(k, "int", ToYaml(v), s); }
  void Field(const char* k, long long& v, const FieldSpec& s) override {
    Add(k, "int", ToYaml(v), s);
  }
  void Field(const char* k, double& v, const FieldSpec& s) override {
    Add(k, "double", ToYaml(v), s);
  }
  void Field(const char* k, std::string& v, const FieldSpec& s) override {
    Add(k, "string", ToYaml(v), s);
  }
  void Field(const char* k, std::vector<double>& v, const FieldSpec& s) override {
    Add(k, "list of double", ToYaml(v), s);
  }
  void Field(const char* k, std::vector<std::string>& v, const FieldSpec& s) override {
    Add(k, "list of string", ToYaml(v), s);
  }

 protected:
  void OnList(const std::string& path, const FieldSpec& spec, std::size_t* count) override {
    options.push_back({path, "list of sections", "[]", spec});
    *count = 0;  // the defaults' items are not listed; the schema item documents the fields
  }
  bool VisitsItemSchema() const override { return true; }

 private:
  void Add(const char* key, const char* type, std::string value, const FieldSpec& spec) {
    options.push_back({PathOf(key), type, std::move(value), spec});
  }
};

[[noreturn]] void ThrowRange(const std::string& source, const std::string& key,
                             const std::string& value, const FieldSpec& spec) {
  ErrorLocation loc;
  loc.file = source;
  loc.key = key;
  throw Error(ErrorKind::kConfig, loc,
              "value " + value + " is out of range; expected " + DocLine(spec));
}

class Validator : public PathVisitor {
 public:
  explicit Validator(std::string source) : source_(std::move(source)) {}
  void Field(const char*, bool&, const FieldSpec&) override {}
  void Field(const char* k, int& v, const FieldSpec& s) override {
    Check(k, static_cast<double>(v), s);
  }
  void Field(const char* k, long long& v, const FieldSpec& s) override {
    Check(k, static_cast<double>(v), s);
  }
  void Field(const char* k, double& v, const FieldSpec& s) override { Check(k, v, s); }
  void Field(const char* k, std::string& v, const FieldSpec& s) override {
    if (!s.choices.empty() && std::find(s.choices.begin(), s.choices.end(), v) == s.choices.end()) {
      ThrowRange(source_, PathOf(k), Quote(v), s);
    }
  }
  void Field(const char* k, std::vector<double>& v, const FieldSpec& s) override {
    for (double x : v) Check(k, x, s);
  }
  void Field(const char* k, std::vector<std::string>& v, const FieldSpec& s) override {
    for (auto& x : v) Field(k, x, s);
  }

 private:
  void Check(const char* k, double v, const FieldSpec& s) {
    if (!std::isfinite(v) || (s.min && v < *s.min) || (s.max && v > *s.max)) {
      ThrowRange(source_, PathOf(k), FormatDouble(v), s);
    }
  }
  std::string source_;
};

}  // namespace

ConfigOverride ParseOverride(const std::string& text) {
  const auto eq = text.find('=');
  ConfigOverride o;
  if (eq != std::string::npos) {
    o.key = std::string(Trim(std::string_view(text).substr(0, eq)));
    o.value = std::string(Trim(std::string_view(text).substr(eq + 1)));
  }
  if (eq == std::string::npos || o.key.empty()) {
    ErrorLocation loc;
    loc.file = "--set " + text;
    throw Error(ErrorKind::kConfig, loc, "expected KEY=VALUE, e.g. dataset.kitti.scan_rate_hz=10");
  }
  return o;
}

void ValidateConfig(const VisitFn& visit, const std::string& source_name) {
  Validator v(source_name);
  visit(v);
}

std::string WriteYaml(const VisitFn& visit, const std::string& header_comment) {
  YamlWriter w;
  visit(w);
  std::string out;
  if (!header_comment.empty()) {
    for (auto line : Split(header_comment, "\n")) out += "# " + std::string(line) + "\n";
  }
  return out + w.str();
}

std::vector<OptionInfo> ListOptions(const VisitFn& visit) {
  OptionLister l;
  visit(l);
  return l.options;
}

std::string DescribeOptions(const VisitFn& visit) {
  const auto options = ListOptions(visit);
  std::size_t wk = 3, wt = 4, wv = 7;
  for (const auto& o : options) {
    wk = std::max(wk, o.key.size());
    wt = std::max(wt, o.type.size());
    wv = std::max(wv, std::min<std::size_t>(o.default_value.size(), 24));
  }
  std::ostringstream out;
  auto pad = [](const std::string& s, std::size_t w) {
    return s.size() >= w ? s + " " : s + std::string(w - s.size() + 1, ' ');
  };
  out << pad("key", wk) << pad("type", wt) << pad("default", wv) << "unit and meaning\n";
  for (const auto& o : options) {
    out << pad(o.key, wk) << pad(o.type, wt) << pad(o.default_value, wv) << DocLine(o.spec) << "\n";
  }
  return out.str();
}

}  // namespace fieldslam::core
