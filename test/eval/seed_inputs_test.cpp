// Seed-metric inputs: scores of CSV series (and their errors naming file:line), rasters from
// ESRI grids compared along parsed profiles.
#include "eval/seed_inputs.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "test/support/files.hpp"

namespace fieldslam::eval {
namespace {

const char* kGt = "segment,width,height\ns1,2.0,0.5\ns2,2.5,0.4\ns3,3.0,0.6\ns4,2.0,0.5\n";
const char* kEst = "segment,width,height\ns1,1.9,0.5\ns2,2.6,0.44\ns3,3.0,0.57\ns4,2.1,0.45\n";

TEST(SeedInputs, ScoresWidthAndHeight) {
  const io::CsvTable gt = io::ParseCsvTable(kGt, "gt.csv");
  const io::CsvTable est = io::ParseCsvTable(kEst, "est.csv");
  EXPECT_EQ(DefaultSeriesColumns(gt, est), (std::vector<std::string>{"width", "height"}));
  const SeriesScore w = ScoreSeries(gt, est, "width");
  EXPECT_NEAR(w.score_percent, 96.5, 1e-12);  // 100 - (5 + 4 + 0 + 5) / 4
  EXPECT_NEAR(w.mean_abs_error, 0.075, 1e-12);
  EXPECT_NEAR(ScoreSeries(gt, est, "height").score_percent, 93.75, 1e-12);
  const auto json = nlohmann::json::parse(SeriesScoresToJson("gt.csv", "est.csv", {w}));
  EXPECT_EQ(json.at("series").at(0).at("column"), "width");
}

TEST(SeedInputs, SeriesErrorsNameFileAndLine) {
  const io::CsvTable gt = io::ParseCsvTable(kGt, "gt.csv");
  const io::CsvTable short_est = io::ParseCsvTable("width\n1\n2\n", "short.csv");
  const core::Error len = test::Catch([&] { ScoreSeries(gt, short_est, "width"); });
  EXPECT_NE(len.message().find("has 2 rows but the ground truth gt.csv has 4"), std::string::npos);
  const io::CsvTable zero = io::ParseCsvTable("width\n1\n0\n", "zero.csv");
  const core::Error z = test::Catch([&] { ScoreSeries(zero, zero, "width"); });
  EXPECT_EQ(z.location().file, "zero.csv");
  EXPECT_EQ(z.location().line, 3);
  const io::CsvTable other = io::ParseCsvTable("depth\n1\n", "o.csv");
  EXPECT_NE(test::Catch([&] { DefaultSeriesColumns(gt, other); }).message().find("--column"),
            std::string::npos);
}

TEST(SeedInputs, ProfilesOverGridRasters) {
  const io::AsciiGrid ga = io::ParseEsriAsciiGrid(
      "ncols 4\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n0 1 2 3\n0 1 2 3\n", "a.asc");
  const io::AsciiGrid gb = io::ParseEsriAsciiGrid(
      "ncols 4\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n0.5 1.5 2.5 3.5\n"
      "0.5 1.5 2.5 3.5\n",
      "b.asc");
  const Profile p = ParseProfile("west-east:0.5,1.5,3.5,1.5", 1.0, 0);
  EXPECT_EQ(p.name, "west-east");
  ASSERT_EQ(p.vertices.size(), 2u);
  const auto r = CompareRastersAlongProfiles(RasterFromGrid(ga), RasterFromGrid(gb), {p});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].samples, 4u);
  EXPECT_NEAR(r[0].rmse_m, 0.5, 1e-6);
  EXPECT_NEAR(r[0].bias_m, 0.5, 1e-6);
  ASSERT_TRUE(r[0].pearson.has_value());
  EXPECT_NEAR(*r[0].pearson, 1.0, 1e-9);
  EXPECT_EQ(ParseProfile("0,0,1,1,2,0", 0.5, 2).name, "profile 3");
  EXPECT_EQ(test::Catch([] { ParseProfile("0,0,1", 0.5, 0); }).kind(),
            core::ErrorKind::kInvalidArgument);
  EXPECT_EQ(test::Catch([] { ParseProfile("0,0,x,1", 0.5, 0); }).kind(),
            core::ErrorKind::kInvalidArgument);
}

}  // namespace
}  // namespace fieldslam::eval
