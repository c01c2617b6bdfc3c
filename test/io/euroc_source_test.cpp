// Tests io/euroc_source.hpp: the real V1_01 excerpt and generated bad mav0 folders.
#include "io/euroc_source.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/dataset.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

using test::Catch;
namespace fs = std::filesystem;

using test::WriteText;

// Data rows of a csv, counted and stamped independently of the reader.
struct CsvFacts {
  std::size_t rows = 0;
  long long first = 0, last = 0;
};
CsvFacts Facts(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  CsvFacts f;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const long long stamp = std::stoll(line.substr(0, line.find(',')));
    if (f.rows == 0) f.first = stamp;
    f.last = stamp;
    ++f.rows;
  }
  return f;
}

TEST(EurocSource, V101ExcerptCountsAndStamps) {
  FIELDSLAM_REQUIRE_SHARED_DATA("euroc_v101_excerpt");
  const std::string root = test::SharedDataPath("euroc_v101_excerpt");
  const CsvFacts imu = Facts(root + "/mav0/imu0/data.csv");
  const CsvFacts cam0 = Facts(root + "/mav0/cam0/data.csv");
  const CsvFacts cam1 = Facts(root + "/mav0/cam1/data.csv");
  ASSERT_EQ(cam0.rows, 40u);
  ASSERT_EQ(cam0.rows, cam1.rows);
  auto logger = std::make_shared<core::MemoryLogger>();
  auto source = OpenDataset(root, {}, logger);
  EXPECT_EQ(source->SizeHint(), imu.rows + cam0.rows);
  std::size_t n_imu = 0, n_stereo = 0;
  long long first_imu = -1, last_imu = -1, first_cam = -1, last_cam = -1;
  core::Timestamp previous = 0;
  while (auto m = source->Next()) {
    const core::Timestamp t = core::StampOf(*m);
    ASSERT_GE(t, previous);
    previous = t;
    if (std::holds_alternative<core::ImuSample>(*m)) {
      if (n_imu++ == 0) first_imu = t;
      last_imu = t;
    } else {
      const auto& f = *std::get<std::shared_ptr<const core::StereoFrame>>(*m);
      ASSERT_EQ(f.left.width, 752);
      ASSERT_EQ(f.left.height, 480);
      ASSERT_EQ(f.right.width, 752);
      if (n_stereo++ == 0) first_cam = t;
      last_cam = t;
    }
  }
  EXPECT_EQ(n_imu, imu.rows);
  EXPECT_EQ(n_stereo, cam0.rows);
  EXPECT_EQ(first_imu, imu.first);
  EXPECT_EQ(last_imu, imu.last);
  EXPECT_EQ(first_cam, cam0.first);
  EXPECT_EQ(last_cam, cam0.last);
  EXPECT_EQ(logger->Count(core::LogLevel::kWarning), 0u);
}

TEST(EurocSource, V101ExcerptCalibration) {
  FIELDSLAM_REQUIRE_SHARED_DATA("euroc_v101_excerpt");
  // The folder holding mav0 and mav0 itself are both accepted.
  for (const char* where : {"euroc_v101_excerpt", "euroc_v101_excerpt/mav0"}) {
    const DatasetInfo info = InspectDataset(test::SharedDataPath(where));
    EXPECT_EQ(info.format, "euroc");
    EXPECT_TRUE(info.has_imu);
    EXPECT_TRUE(info.has_stereo);
    EXPECT_FALSE(info.has_lidar);
    EXPECT_EQ(info.counts.at("imu"), Facts(info.path + "/imu0/data.csv").rows);
    EXPECT_EQ(info.counts.at("stereo"), 40u);
    ASSERT_TRUE(info.calibration.stereo.has_value());
    const auto& left = info.calibration.stereo->left;
    EXPECT_DOUBLE_EQ(left.fx, 458.654);
    EXPECT_DOUBLE_EQ(left.fy, 457.296);
    EXPECT_DOUBLE_EQ(left.cx, 367.215);
    EXPECT_DOUBLE_EQ(left.cy, 248.375);
    EXPECT_EQ(left.width, 752);
    EXPECT_EQ(left.height, 480);
    EXPECT_EQ(left.distortion_model, core::DistortionModel::kRadialTangential);
    ASSERT_EQ(left.distortion_coefficients.size(), 4u);
    EXPECT_DOUBLE_EQ(left.distortion_coefficients[0], -0.28340811);
    EXPECT_FALSE(info.calibration.stereo->rectified);
    EXPECT_NEAR(info.calibration.stereo->Baseline(), 0.110, 0.002);  // the VI-sensor's 11 cm
    ASSERT_TRUE(info.calibration.imu.has_value());
    EXPECT_DOUBLE_EQ(info.calibration.imu->gyroscope_noise_density, 1.6968e-04);
    EXPECT_DOUBLE_EQ(info.calibration.imu->accelerometer_random_walk, 3.0e-3);
    EXPECT_DOUBLE_EQ(info.calibration.imu->rate_hz, 200.0);
    EXPECT_DOUBLE_EQ(info.calibration.camera_rate_hz, 20.0);
    ASSERT_TRUE(info.calibration.BodySensor("cam0").has_value());
    EXPECT_NEAR(info.calibration.BodySensor("cam0")->translation.x(), -0.0216401454975, 1e-12);
    EXPECT_EQ(info.calibration.body_frame, "imu0");
    EXPECT_TRUE(info.ground_truth_path.empty());  // the excerpt ships TUM beside mav0 only
  }
}

// A mav0 folder with the given csv bodies (header lines added).
std::string MakeMav0(const std::string& dir, const std::string& imu_rows,
                     const std::string& cam0_rows, const std::string& cam1_rows) {
  const std::string mav0 = dir + "/mav0";
  WriteText(mav0 + "/imu0/data.csv", "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n" + imu_rows);
  WriteText(mav0 + "/cam0/data.csv", "#timestamp [ns],filename\n" + cam0_rows);
  WriteText(mav0 + "/cam1/data.csv", "#timestamp [ns],filename\n" + cam1_rows);
  fs::create_directories(mav0 + "/cam0/data");
  fs::create_directories(mav0 + "/cam1/data");
  return mav0;
}

TEST(EurocSource, ImuRowsWithNanDuplicatesAndBackwardStamps) {
  const std::string dir = test::MakeTempDir("euroc_imu");
  const std::string mav0 = MakeMav0(dir,
                                    "100,0,0,0,0,0,9.81\n"
                                    "200,0,0,nan,0,0,9.81\n"
                                    "300,0.1,0.2,0.3,1,2,3\r\n"
                                    "300,0,0,0,0,0,9.81\n"
                                    "250,0,0,0,0,0,9.81\n"
                                    "\n"
                                    "400,0,0,0,0,inf,9.81\n"
                                    "500,0,0,0,0,0,9.81\n",
                                    "", "");
  auto logger = std::make_shared<core::MemoryLogger>();
  auto source = OpenDataset(dir, {}, logger);
  std::vector<core::ImuSample> samples;
  while (auto m = source->Next()) samples.push_back(std::get<core::ImuSample>(*m));
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[0].stamp_ns, 100);
  EXPECT_EQ(samples[1].stamp_ns, 300);
  EXPECT_EQ(samples[1].gyro, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(samples[1].accel, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(samples[2].stamp_ns, 500);
  const std::string csv = mav0 + "/imu0/data.csv";
  EXPECT_TRUE(logger->Contains(csv + ":3: NaN/inf", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains(csv + ":5: duplicated", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains(csv + ":6: backward", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains(csv + ":8: NaN/inf", core::LogLevel::kWarning));
}

TEST(EurocSource, MissingColumnsNameFileLineAndExpectedCount) {
  const std::string dir = test::MakeTempDir("euroc_columns");
  const std::string mav0 = MakeMav0(dir, "100,0,0,0,0,0,9.81\n200,0,0,0,0,0\n", "", "");
  auto source = OpenDataset(dir);
  ASSERT_TRUE(source->Next().has_value());
  const auto e = Catch([&] { source->Next(); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, mav0 + "/imu0/data.csv");
  EXPECT_EQ(e.location().line, 3);
  EXPECT_NE(e.message().find("expected 7"), std::string::npos);

  const std::string dir2 = test::MakeTempDir("euroc_columns_cam");
  const std::string mav2 = MakeMav0(dir2, "", "100\n", "100,100.png\n");
  const auto c = Catch([&] { OpenDataset(dir2)->Next(); });
  EXPECT_EQ(c.location().file, mav2 + "/cam0/data.csv");
  EXPECT_EQ(c.location().line, 2);
  EXPECT_NE(c.message().find("expected 2"), std::string::npos);

  const std::string dir3 = test::MakeTempDir("euroc_number");
  MakeMav0(dir3, "1x0,0,0,0,0,0,9.81\n", "", "");
  EXPECT_EQ(Catch([&] { OpenDataset(dir3)->Next(); }).location().line, 2);
}

TEST(EurocSource, UnpairedAndUnreadableFramesAreSkipped) {
  FIELDSLAM_REQUIRE_SHARED_DATA("euroc_v101_excerpt");
  const std::string dir = test::MakeTempDir("euroc_frames");
  const std::string mav0 = MakeMav0(dir, "", "100,a.png\n200,b.png\n300,c.png\n400,d.png\n",
                                    "100,a.png\n250,x.png\n300,c.png\n400,d.png\n");
  const std::string real =
      test::SharedDataPath("euroc_v101_excerpt/mav0/cam0/data/1403715273262142976.png");
  for (const char* cam : {"cam0", "cam1"}) {
    for (const char* name : {"a.png", "b.png", "x.png", "d.png"}) {
      fs::copy_file(real, mav0 + "/" + cam + "/data/" + name);
    }
  }
  WriteText(mav0 + "/cam0/data/c.png", "garbage");
  WriteText(mav0 + "/cam1/data/c.png", "garbage");
  auto logger = std::make_shared<core::MemoryLogger>();
  auto source = OpenDataset(dir, {}, logger);
  std::vector<core::Timestamp> stamps;
  while (auto m = source->Next()) stamps.push_back(core::StampOf(*m));
  EXPECT_EQ(stamps, (std::vector<core::Timestamp>{100, 400}));
  EXPECT_TRUE(logger->Contains(mav0 + "/cam0/data.csv:3: frame 200 ns has no partner",
                               core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains(mav0 + "/cam1/data.csv:3: frame 250 ns has no partner",
                               core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains(mav0 + "/cam0/data/c.png: unreadable", core::LogLevel::kWarning));

  // Without decoding, the pairs carry paths only and the corrupt frame passes.
  DatasetOptions options;
  options.decode_images = false;
  auto fast = OpenDataset(dir, options);
  std::size_t n = 0;
  while (auto m = fast->Next()) {
    EXPECT_TRUE(std::get<std::shared_ptr<const core::StereoFrame>>(*m)->left.empty());
    ++n;
  }
  EXPECT_EQ(n, 3u);
}

TEST(EurocSource, SensorYamlWithOpenCvDirectiveAndErrors) {
  const std::string dir = test::MakeTempDir("euroc_yaml");
  const std::string mav0 = MakeMav0(dir, "100,0,0,0,0,0,9.81\n", "", "");
  WriteText(mav0 + "/imu0/sensor.yaml",
            "%YAML:1.0\nsensor_type: imu\nT_BS:\n  cols: 4\n  rows: 4\n"
            "  data: [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"
            "rate_hz: 100\ngyroscope_noise_density: 0.001\n");
  const EurocLayout layout = FindEurocLayout(dir);
  const auto rig = ReadEurocCalibration(layout);
  ASSERT_TRUE(rig.imu.has_value());
  EXPECT_DOUBLE_EQ(rig.imu->rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(rig.imu->gyroscope_noise_density, 0.001);
  EXPECT_DOUBLE_EQ(rig.BodySensor("imu0")->translation.x(), 0.5);
  EXPECT_FALSE(rig.stereo.has_value());

  WriteText(mav0 + "/cam0/sensor.yaml",
            "%YAML:1.0\nsensor_type: camera\nT_BS:\n  data: [1, 0, 0]\n");
  const auto e = Catch([&] { ReadEurocCalibration(FindEurocLayout(dir)); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, mav0 + "/cam0/sensor.yaml");
  EXPECT_EQ(e.location().line, 4);
  for (const char* text : {"T_BS:\n  cols: 4\n", "T_BS:\n  data: {a: 1}\n", "- 1\n- 2\n",
                           "intrinsics: 5\n", "rate_hz: [1]\n", "resolution: [a, b]\n",
                           "resolution: [7.5e70, 480]\n", "distortion_model: [x]\n"}) {
    WriteText(mav0 + "/cam0/sensor.yaml", std::string("%YAML:1.0\n") + text);
    const auto bad = Catch([&] { ReadEurocCalibration(FindEurocLayout(dir)); });
    EXPECT_EQ(bad.kind(), core::ErrorKind::kInput) << text;
    EXPECT_EQ(bad.location().file, mav0 + "/cam0/sensor.yaml") << text;
  }
  WriteText(mav0 + "/cam0/sensor.yaml", "%YAML:1.0\nintrinsics: [1, 2, 3\nrate_hz: 20\n");
  const auto y = Catch([&] { InspectDataset(dir); });
  EXPECT_EQ(y.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(y.location().file, mav0 + "/cam0/sensor.yaml");
  EXPECT_TRUE(y.location().line.has_value());
}

TEST(EurocSource, WindowAndMissingFiles) {
  const std::string dir = test::MakeTempDir("euroc_window");
  std::string rows;
  for (int i = 0; i < 100; ++i) {
    rows += std::to_string(1'000'000'000LL + i * 5'000'000LL) + ",0,0,0,0,0,9.81\n";
  }
  MakeMav0(dir, rows, "", "");
  DatasetOptions options;
  options.start_s = 0.1;
  options.duration_s = 0.2;
  auto source = OpenDataset(dir, options);
  std::vector<core::Timestamp> stamps;
  while (auto m = source->Next()) stamps.push_back(core::StampOf(*m));
  ASSERT_EQ(stamps.size(), 41u);
  EXPECT_EQ(stamps.front(), 1'100'000'000);
  EXPECT_EQ(stamps.back(), 1'300'000'000);

  fs::remove(dir + "/mav0/imu0/data.csv");
  options = {};
  options.stereo = false;
  options.format = "euroc";
  // No IMU csv and no stereo selected: nothing to stream, but no error.
  EXPECT_FALSE(OpenDataset(dir, options)->Next().has_value());
  const auto e = Catch([&] { OpenEuroc(dir, EurocSourceOptions{}); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kNotFound);
  EXPECT_NE(e.location().file.find("imu0/data.csv"), std::string::npos);
  EXPECT_EQ(Catch([] { FindEurocLayout("/nonexistent/mav0"); }).kind(), core::ErrorKind::kNotFound);
}

}  // namespace
}  // namespace fieldslam::io
