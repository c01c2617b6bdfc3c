// Sections declared by a registry (core::SectionSpec): the renamed section is still read under
// its old name, with a warning; typed counters never create what they are asked for.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/counters.hpp"
#include "core/error.hpp"

namespace fieldslam::core {
namespace {

struct GraphOptions {
  double sigma_m = 0.05;
  int passes = 1;
  void Visit(ConfigVisitor& v) {
    v.Field("sigma_m", sigma_m, Spec("m", "noise").Min(0.0));
    v.Field("passes", passes, Spec("", "passes").Min(0));
  }
};

/// A root of one fixed section and one registry section with an old name.
struct Root {
  GraphOptions fixed;
  std::vector<SectionSpec> specs = {
      SectionSpec::Of<GraphOptions>("lidar_frontend", "graph side", "lidar_backend")};
  std::unique_ptr<SectionOptions> declared = specs[0].make_defaults();
  void Visit(ConfigVisitor& v) {
    v.Section("fixed", fixed, "a fixed section");
    v.Section(specs[0].name.c_str(), *declared, specs[0].doc.c_str(),
              specs[0].deprecated_alias.c_str());
  }
  const GraphOptions& graph() const {
    return dynamic_cast<const SectionOptionsOf<GraphOptions>&>(*declared).value;
  }
};

TEST(ConfigSections, TheOldNameIsReadWithAWarning) {
  Root r;
  const auto warnings =
      LoadYamlText("lidar_backend:\n  sigma_m: 0.2\n", "old.yaml", {}, VisitOf(r));
  EXPECT_DOUBLE_EQ(r.graph().sigma_m, 0.2);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("'lidar_backend' is the old name of 'lidar_frontend'"),
            std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[0].find("old.yaml"), std::string::npos) << warnings[0];
}

TEST(ConfigSections, TheNewNameNeedsNoWarningAndAnOldOverrideJoinsIt) {
  Root r;
  EXPECT_TRUE(LoadYamlText("lidar_frontend:\n  sigma_m: 0.2\n", "new.yaml",
                           {ParseOverride("lidar_backend.passes=3")}, VisitOf(r))
                  .size() == 1u);  // the override used the old name
  EXPECT_DOUBLE_EQ(r.graph().sigma_m, 0.2);
  EXPECT_EQ(r.graph().passes, 3);
  Root clean;
  EXPECT_TRUE(
      LoadYamlText("lidar_frontend:\n  sigma_m: 0.2\n", "new.yaml", {}, VisitOf(clean)).empty());
}

TEST(ConfigSections, AKeySetUnderBothNamesIsAnError) {
  Root r;
  try {
    LoadYamlText("lidar_frontend:\n  sigma_m: 0.2\nlidar_backend:\n  sigma_m: 0.3\n", "both.yaml",
                 {}, VisitOf(r));
    FAIL() << "accepted a key under both names";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
    EXPECT_NE(std::string(e.what()).find("both"), std::string::npos) << e.what();
  }
}

TEST(ConfigSections, ASectionLoaderKnowsTheOldNames) {
  Root r;
  GraphOptions g;
  const std::string path = ::testing::TempDir() + "sections_old.yaml";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("lidar_backend:\n  passes: 4\n", f);
    std::fclose(f);
  }
  FileSectionLoader(path, {ParseOverride("lidar_backend.sigma_m=0.7")}, r.specs)("lidar_frontend",
                                                                                 VisitOf(g));
  EXPECT_EQ(g.passes, 4);
  EXPECT_DOUBLE_EQ(g.sigma_m, 0.7);
  std::remove(path.c_str());
}

TEST(Counters, ReadingAMissingCounterThrowsAndCreatesNothing) {
  Counters c;
  c.Add("accepted");
  c.Add("accepted", 2.0);
  c.Set("held", 1.0);
  EXPECT_DOUBLE_EQ(c.at("accepted"), 3.0);
  EXPECT_THROW(c.at("acepted"), Error);
  EXPECT_FALSE(c.Has("acepted"));
  EXPECT_DOUBLE_EQ(c.ValueOr("rejected", 0.0), 0.0);
  EXPECT_EQ(c.size(), 2u);
}

}  // namespace
}  // namespace fieldslam::core
