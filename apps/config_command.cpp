// `fieldslam config`: every option with its default, unit and doc; checking and resolving
// experiment files (YAML keys equal the Options field names; see core/config.hpp).
#include <filesystem>

#include "apps/app_config.hpp"
#include "apps/commands.hpp"
#include "apps/component_names.hpp"
#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/strings.hpp"

namespace fieldslam::apps {

namespace {

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == '|') ? std::string("\\|") : std::string(1, c);
  return out;
}

/// One table per top-level section: key, type, default, unit, meaning.
std::string MarkdownTable(const std::vector<core::OptionInfo>& options) {
  std::string out;
  std::string section;
  for (const auto& o : options) {
    const std::string top = o.key.substr(0, o.key.find('.'));
    if (top != section) {
      section = top;
      out += "\n#### `" + section +
             "`\n\n| key | type | default | unit | meaning |\n"
             "|---|---|---|---|---|\n";
    }
    std::string meaning = o.spec.doc;
    if (o.spec.min || o.spec.max) {
      meaning += " (range " + (o.spec.min ? core::FormatDouble(*o.spec.min) : "-inf") + " .. " +
                 (o.spec.max ? core::FormatDouble(*o.spec.max) : "inf") + ")";
    }
    if (!o.spec.choices.empty()) {
      meaning += " (one of:";
      for (const auto& c : o.spec.choices) meaning += " `" + c + "`";
      meaning += ")";
    }
    out += "| `" + o.key + "` | " + o.type + " | `" + Escape(o.default_value) + "` | " +
           Escape(o.spec.unit) + " | " + Escape(meaning) + " |\n";
  }
  return out;
}

}  // namespace

void AddConfigCommand(CLI::App& app, Console& console) {
  auto* cmd = app.add_subcommand(
      "config",
      "List every option with its default, unit and doc line, or check and resolve a "
      "config file");
  auto defaults = std::make_shared<bool>(false);
  auto yaml = std::make_shared<bool>(false);
  auto markdown = std::make_shared<bool>(false);
  auto file = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  cmd->add_flag("--defaults", *defaults, "Print every option: key, type, default, unit, doc");
  cmd->add_flag("--yaml", *yaml,
                "With --defaults: print them as a commented YAML file to start an experiment "
                "from");
  cmd->add_flag("--markdown", *markdown,
                "With --defaults: print them as a Markdown table (docs/CONFIG.md)");
  cmd->add_option("--check", *file,
                  "Load this YAML file strictly (unknown keys, wrong types and out-of-range "
                  "values are errors naming file:line) and print the resolved config")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", *sets,
                  "Override a key: --set dataset.kitti.scan_rate_hz=10 "
                  "(repeatable; applied after the file)");
  cmd->add_option("--out", *out, "With --check: write the resolved config to OUT/config.yaml");
  cmd->require_option(1, 5);
  cmd->callback([&console, defaults, yaml, markdown, file, sets, out] {
    if (*defaults && !file->empty()) {
      throw CLI::ValidationError("--defaults and --check exclude each other");
    }
    if (!*defaults && file->empty()) {
      throw CLI::ValidationError("give --defaults or --check FILE");
    }
    if ((*yaml || *markdown) && !*defaults) {
      throw CLI::ValidationError("--yaml and --markdown go with --defaults");
    }
    if (*yaml && *markdown) throw CLI::ValidationError("--yaml and --markdown exclude each other");
    if (!out->empty() && file->empty()) throw CLI::ValidationError("--out goes with --check");
    std::vector<core::ConfigOverride> overrides;
    for (const auto& s : *sets) overrides.push_back(core::ParseOverride(s));

    AppConfig config;
    if (*defaults) {
      if (!overrides.empty())
        core::LoadYamlText("{}", "defaults", overrides, core::VisitOf(config));
      if (*markdown) {
        console.Out(MarkdownTable(core::ListOptions(core::VisitOf(config))));
      } else {
        console.Out(*yaml ? core::WriteYaml(core::VisitOf(config), kConfigHeader)
                          : core::DescribeOptions(core::VisitOf(config)));
      }
      return;
    }
    for (const auto& w : core::LoadYamlFile(*file, overrides, core::VisitOf(config)))
      console.logger()->Warn(w);
    // What `fieldslam run` refuses before reading data, refused here too.
    CheckComponentNames(config, frontends::DefaultFrontendRegistry(),
                        mappers::DefaultMapperRegistry(), *file, overrides);
    const std::string resolved = core::WriteYaml(
        core::VisitOf(config), std::string(kConfigHeader) + "\nresolved from " + *file);
    if (out->empty()) {
      console.Out(resolved);
    } else {
      const std::string path = (std::filesystem::path(*out) / "config.yaml").string();
      core::WriteFileAtomically(path, resolved);
      console.Out(*file + ": ok; resolved config written to " + path);
    }
  });
}

}  // namespace fieldslam::apps
