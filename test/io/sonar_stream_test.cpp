// io/sonar_stream.hpp: the simulator's sonar0 rows and sensor.yaml, bad rows, and the sonar as a
// stream of an ASL dataset (dataset.sonar) and in the dataset's inspection.
#include "io/sonar_stream.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "io/dataset.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

const char* kYaml =
    "sensor_type: sonar\nT_BS:\n  cols: 4\n  rows: 4\n  data: [0, 0, 1, 0.1, 0, 1, 0, 0, -1, 0, 0, "
    "-0.05, 0, 0, 0, 1]\nrate_hz: 20\ncone_deg: 15\nmin_range_m: 0.02\nmax_range_m: 4\n";

TEST(SonarStream, ReadsRowsAndSkipsBadValues) {
  const std::string dir = test::MakeTempDir("sonar_rows");
  test::WriteText(dir + "/sensor.yaml", kYaml);
  test::WriteText(dir + "/data.csv",
                  "#timestamp [ns],range [m],valid,true_range [m]\n"
                  "1000,0.3500,1,0.3490\n"
                  "2000,0.0000,0,0.0000\n"
                  "3000,nan,1,0.3\n"    // skipped: not finite
                  "4000,0.3,2,0.3\n"    // skipped: valid not 0/1
                  "5000,9.0,1,9.0\n"    // beyond max range: no echo
                  "5000,0.31,1,0.31\n"  // duplicated stamp: skipped
                  "6000,0.32,1\n");     // three columns are enough
  const SonarSensor s = ReadSonarSensorYaml(dir + "/sensor.yaml");
  EXPECT_DOUBLE_EQ(s.rate_hz, 20.0);
  EXPECT_DOUBLE_EQ(s.cone_deg, 15.0);
  EXPECT_NEAR((s.T_body_sonar.rotation * Eigen::Vector3d::UnitX()).z(), -1.0, 1e-9);
  EXPECT_NEAR(s.T_body_sonar.translation.x(), 0.1, 1e-12);
  auto logger = std::make_shared<core::MemoryLogger>();
  const auto rows = ReadSonarCsv(dir + "/data.csv", s, logger);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].stamp_ns, 1000);
  EXPECT_TRUE(rows[0].valid);
  EXPECT_DOUBLE_EQ(rows[0].range_m, 0.35);
  EXPECT_NEAR(rows[0].cone_rad, 15.0 * M_PI / 180.0, 1e-12);
  EXPECT_FALSE(rows[1].valid);
  EXPECT_FALSE(rows[2].valid);  // 9 m > max range
  EXPECT_EQ(rows[3].stamp_ns, 6000);
  std::string warnings;
  for (const auto& r : logger->records()) warnings += r.message + "\n";
  EXPECT_NE(warnings.find("data.csv:4:"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("data.csv:5:"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("data.csv:7:"), std::string::npos) << warnings;
}

TEST(SonarStream, MalformedRowsNameFileAndLine) {
  const std::string dir = test::MakeTempDir("sonar_bad");
  for (const auto& [text, line] :
       {std::pair{"#h\n1000,0.3,1\n2000,0.3\n", 3}, std::pair{"#h\n1000,abc,1\n", 2},
        std::pair{"#h\n\n12x,0.3,1\n", 3}}) {
    test::WriteText(dir + "/data.csv", text);
    try {
      ReadSonarCsv(dir + "/data.csv", SonarSensor{});
      ADD_FAILURE() << "no error for " << text;
    } catch (const core::Error& e) {
      EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
      EXPECT_NE(std::string(e.what()).find("data.csv:" + std::to_string(line)), std::string::npos)
          << e.what();
    }
  }
  test::WriteText(dir + "/sensor.yaml", "cone_deg: 200\n");
  EXPECT_THROW(ReadSonarSensorYaml(dir + "/sensor.yaml"), core::Error);
  EXPECT_THROW(ReadSonarCsv(dir + "/missing.csv", SonarSensor{}), core::Error);
}

TEST(SonarStream, IsAStreamOfTheDatasetWhenAskedFor) {
  const std::string dir = test::MakeTempDir("sonar_dataset");
  test::WriteText(dir + "/mav0/imu0/data.csv", "#timestamp,w,w,w,a,a,a\n1500,0,0,0,0,0,9.81\n");
  test::WriteText(dir + "/mav0/sonar0/sensor.yaml", kYaml);
  test::WriteText(dir + "/mav0/sonar0/data.csv", "#h\n1000,0.35,1,0.35\n2000,0.36,1,0.36\n");
  const DatasetInfo info = InspectDataset(dir);
  EXPECT_TRUE(info.has_sonar);
  EXPECT_EQ(info.counts.at("sonar"), 2u);
  ASSERT_TRUE(info.calibration.T_body_sensor.count("sonar0"));
  DatasetOptions options;
  options.stereo = false;
  auto plain = OpenDataset(dir, options);
  int sonar = 0, imu = 0;
  while (auto m = plain->Next()) (std::holds_alternative<core::SonarRange>(*m) ? sonar : imu)++;
  EXPECT_EQ(sonar, 0);  // off by default: runs stay as they were
  EXPECT_EQ(imu, 1);
  options.sonar = true;
  auto with = OpenDataset(dir, options);
  std::vector<std::string> kinds;
  while (auto m = with->Next()) kinds.push_back(core::KindOf(*m));
  EXPECT_EQ(kinds, (std::vector<std::string>{"sonar", "imu", "sonar"}));
}

}  // namespace
}  // namespace fieldslam::io
