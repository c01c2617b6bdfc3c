#include "core/config.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "test/support/data.hpp"

namespace fieldslam::core {
namespace {

struct ScanOptions {
  double max_range_m = 100.0;
  int rings = 16;
  bool deskew = true;
  std::string kernel = "geman_mcclure";
  std::vector<double> extrinsic = {0, 0, 0};
  void Visit(ConfigVisitor& v) {
    v.Field("max_range_m", max_range_m, Spec("m", "points farther are dropped").Range(0.5, 500));
    v.Field("rings", rings, Spec("", "laser rings").Range(1, 256));
    v.Field("deskew", deskew, Spec("", "correct motion distortion"));
    v.Field("kernel", kernel, Spec("", "robust kernel").Choices({"geman_mcclure", "huber"}));
    v.Field("extrinsic", extrinsic, Spec("m", "lever arm"));
  }
};

struct RootOptions {
  std::string name = "run";
  long long seed = 7;
  ScanOptions scan;
  std::vector<std::string> frontends = {"imu"};
  void Visit(ConfigVisitor& v) {
    v.Field("name", name, Spec("", "experiment name"));
    v.Field("seed", seed, Spec("", "random seed").Min(0));
    v.Section("scan", scan, "LiDAR preprocessing");
    v.Field("frontends", frontends,
            Spec("", "frontends to run").Choices({"imu", "lidar", "visual", "gnss"}));
  }
};

RootOptions Load(const std::string& text, const std::vector<ConfigOverride>& o = {}) {
  RootOptions r;
  LoadYamlText(text, "exp.yaml", o, VisitOf(r));
  return r;
}

Error LoadError(const std::string& text, const std::vector<ConfigOverride>& o = {}) {
  try {
    Load(text, o);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return Error(ErrorKind::kInvalidArgument, {}, "none");
}

TEST(Config, LoadsValuesAndKeepsDefaults) {
  const auto r = Load("name: canal\nscan:\n  max_range_m: 80\n  kernel: huber\n");
  EXPECT_EQ(r.name, "canal");
  EXPECT_DOUBLE_EQ(r.scan.max_range_m, 80.0);
  EXPECT_EQ(r.scan.kernel, "huber");
  EXPECT_EQ(r.scan.rings, 16);
  EXPECT_TRUE(r.scan.deskew);
  EXPECT_EQ(r.seed, 7);
}

TEST(Config, TypoNamesFileLineAndSuggests) {
  const Error e = LoadError("name: a\nscan:\n  max_rnage_m: 80\n");
  EXPECT_EQ(e.kind(), ErrorKind::kConfig);
  EXPECT_EQ(e.location().file, "exp.yaml");
  EXPECT_EQ(e.location().line, 3);
  EXPECT_EQ(e.location().key, "scan.max_rnage_m");
  const std::string what = e.what();
  EXPECT_NE(what.find("exp.yaml:3"), std::string::npos) << what;
  EXPECT_NE(what.find("did you mean 'max_range_m'"), std::string::npos) << what;
}

TEST(Config, UnknownTopLevelSectionSuggests) {
  const Error e = LoadError("scna:\n  rings: 32\n");
  EXPECT_EQ(e.location().line, 1);
  EXPECT_NE(std::string(e.what()).find("did you mean 'scan'"), std::string::npos) << e.what();
}

TEST(Config, UnrelatedUnknownKeyListsKnownKeys) {
  const Error e = LoadError("zzzzzzzzzz: 1\n");
  EXPECT_NE(std::string(e.what()).find("known keys: name seed scan frontends"), std::string::npos)
      << e.what();
}

TEST(Config, WrongTypesAreErrors) {
  EXPECT_NE(std::string(LoadError("scan:\n  rings: many\n").what()).find("expected an integer"),
            std::string::npos);
  EXPECT_NE(std::string(LoadError("scan:\n  rings: 1.5\n").what()).find("expected an integer"),
            std::string::npos);
  EXPECT_NE(std::string(LoadError("scan:\n  deskew: maybe\n").what()).find("true or false"),
            std::string::npos);
  EXPECT_NE(std::string(LoadError("scan:\n  max_range_m: [1]\n").what()).find("a number"),
            std::string::npos);
  EXPECT_NE(std::string(LoadError("scan: 3\n").what()).find("expected a mapping"),
            std::string::npos);
  EXPECT_NE(std::string(LoadError("scan:\n  extrinsic: 1\n").what()).find("list of numbers"),
            std::string::npos);
  EXPECT_NE(std::string(LoadError("scan:\n  max_range_m: .nan\n").what()).find("finite"),
            std::string::npos);
  EXPECT_NE(std::string(LoadError("name:\n").what()).find("no value given"), std::string::npos);
}

TEST(Config, OutOfRangeNamesLineAndRange) {
  const Error e = LoadError("\n\nscan:\n  max_range_m: 0.1\n");
  EXPECT_EQ(e.location().line, 4);
  EXPECT_NE(std::string(e.what()).find("out of range; expected 0.5 .. 500 m"), std::string::npos)
      << e.what();
  EXPECT_NE(std::string(LoadError("seed: -1\n").what()).find("out of range"), std::string::npos);
}

TEST(Config, ChoicesAreCheckedWithSuggestion) {
  const Error e = LoadError("scan:\n  kernel: hubr\n");
  EXPECT_NE(std::string(e.what()).find("did you mean 'huber'"), std::string::npos) << e.what();
  const Error l = LoadError("frontends: [imu, lidr]\n");
  EXPECT_NE(std::string(l.what()).find("did you mean 'lidar'"), std::string::npos) << l.what();
}

TEST(Config, RequiredKeyMissing) {
  struct Req {
    std::string path;
    void Visit(ConfigVisitor& v) { v.Field("path", path, Spec("", "dataset folder").Required()); }
  } req;
  try {
    LoadYamlText("{}", "r.yaml", {}, VisitOf(req));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("required key is missing"), std::string::npos);
    EXPECT_EQ(e.location().key, "path");
  }
}

TEST(Config, InvalidYamlNamesLine) {
  const Error e = LoadError("scan:\n  rings: [1, 2\n");
  EXPECT_EQ(e.kind(), ErrorKind::kConfig);
  EXPECT_TRUE(e.location().line.has_value());
  EXPECT_NE(std::string(e.what()).find("not valid YAML"), std::string::npos);
}

TEST(Config, OverridesApplyAndAreNamedInErrors) {
  const auto r =
      Load("scan:\n  rings: 32\n", {ParseOverride("scan.rings=64"),
                                    ParseOverride("scan.deskew=false"), ParseOverride("name=x")});
  EXPECT_EQ(r.scan.rings, 64);
  EXPECT_FALSE(r.scan.deskew);
  EXPECT_EQ(r.name, "x");
  const Error e = LoadError("{}", {ParseOverride("scan.rigns=64")});
  EXPECT_NE(std::string(e.what()).find("--set scan.rigns"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("did you mean 'rings'"), std::string::npos) << e.what();
  EXPECT_THROW(ParseOverride("scan.rings"), Error);
  EXPECT_THROW(ParseOverride("=3"), Error);
  EXPECT_THROW(Load("{}", {ParseOverride("name.x=3")}), Error);
  const Error s = LoadError("{}", {ParseOverride("scna.rings=64")});
  EXPECT_EQ(s.location().file, "--set scna.rings=64") << s.what();
}

TEST(Config, ResolvedYamlRoundTrips) {
  RootOptions a = Load("name: \"with \\\"quotes\\\"\"\nscan:\n  max_range_m: 0.75\n");
  a.scan.extrinsic = {0.1, -2.5, 1e-7};
  a.frontends = {"imu", "gnss"};
  const std::string yaml = WriteYaml(VisitOf(a), "resolved by a test");
  EXPECT_NE(yaml.find("# points farther are dropped [m] (range 0.5 .. 500)"), std::string::npos)
      << yaml;
  RootOptions b;
  LoadYamlText(yaml, "resolved.yaml", {}, VisitOf(b));
  EXPECT_EQ(b.name, a.name);
  EXPECT_EQ(b.scan.max_range_m, a.scan.max_range_m);
  EXPECT_EQ(b.scan.extrinsic, a.scan.extrinsic);
  EXPECT_EQ(b.frontends, a.frontends);
  EXPECT_EQ(WriteYaml(VisitOf(b), "resolved by a test"), yaml);
}

TEST(Config, ListsEveryOptionWithDefaults) {
  RootOptions r;
  const auto options = ListOptions(VisitOf(r));
  ASSERT_EQ(options.size(), 8u);
  EXPECT_EQ(options[2].key, "scan.max_range_m");
  EXPECT_EQ(options[2].type, "double");
  EXPECT_EQ(options[2].default_value, "100.0");
  EXPECT_EQ(options[2].spec.unit, "m");
  const std::string table = DescribeOptions(VisitOf(r));
  EXPECT_NE(table.find("scan.kernel"), std::string::npos);
  EXPECT_NE(table.find("one of: geman_mcclure huber"), std::string::npos);
}

TEST(Config, SectionOfAFileIgnoresOtherSections) {
  const std::string dir = test::MakeTempDir("config");
  const std::string path = dir + "/exp.yaml";
  std::ofstream(path) << "other:\n  whatever: 1\nscan:\n  rings: 128\n";
  const auto scan = LoadConfigSection<ScanOptions>(
      path, "scan", {ParseOverride("scan.deskew=no"), ParseOverride("other.x=1")});
  EXPECT_EQ(scan.rings, 128);
  EXPECT_FALSE(scan.deskew);
  std::ofstream(path) << "scan:\n  ringz: 128\n";
  try {
    LoadConfigSection<ScanOptions>(path, "scan");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.location().file, path);
    EXPECT_EQ(e.location().line, 2);
  }
  EXPECT_THROW(LoadConfigSection<ScanOptions>(dir + "/missing.yaml", "scan"), Error);
}

TEST(Config, ValidateChecksCurrentValues) {
  RootOptions r;
  EXPECT_NO_THROW(ValidateConfig(VisitOf(r), "defaults"));
  r.scan.rings = 0;
  EXPECT_THROW(ValidateConfig(VisitOf(r), "defaults"), Error);
}

}  // namespace
}  // namespace fieldslam::core
