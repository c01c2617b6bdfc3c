// Tests io/semantic_image_io.hpp and the label0/color0 streams of io/asl_streams.hpp as the
// dataset readers (io/euroc_source.hpp, io/dataset.hpp) yield them, on a tiny generated ASL
// folder.
#include "io/semantic_image_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <variant>
#include <vector>

#include "core/error.hpp"
#include "core/logger.hpp"
#include "io/asl_streams.hpp"
#include "io/dataset.hpp"
#include "io/euroc_source.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

using test::Catch;
namespace fs = std::filesystem;

using test::WriteText;

void WritePng(const std::string& path, const cv::Mat& mat) {
  fs::create_directories(fs::path(path).parent_path());
  ASSERT_TRUE(cv::imwrite(path, mat)) << path;
}

// A 3x2 label image whose pixel (r, c) is the class id 10 * r + c + seed.
cv::Mat Labels(int seed) {
  cv::Mat m(2, 3, CV_8UC1);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c)
      m.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(10 * r + c + seed);
  }
  return m;
}

// A 2x1 colour image: pure red then pure blue (given to OpenCV as B, G, R).
cv::Mat RedBlue() {
  cv::Mat m(1, 2, CV_8UC3);
  m.at<cv::Vec3b>(0, 0) = cv::Vec3b(0, 0, 255);
  m.at<cv::Vec3b>(0, 1) = cv::Vec3b(255, 0, 0);
  return m;
}

constexpr const char* kCameraYaml =
    "%YAML:1.0\nsensor_type: camera\n"
    "T_BS:\n  cols: 4\n  rows: 4\n"
    "  data: [1, 0, 0, 0.25, 0, 1, 0, -0.5, 0, 0, 1, 0.125, 0, 0, 0, 1]\n"
    "rate_hz: 10\nresolution: [3, 2]\ncamera_model: pinhole\n"
    "intrinsics: [300.5, 301.5, 1.5, 1.0]\n"
    "distortion_model: radial-tangential\n"
    "distortion_coefficients: [0.1, -0.2, 0.001, 0.002]\n";

// mav0 with imu0 (50..450 ns every 50), a stereo pair, label0 and color0 at 100..400 ns:
// label0 200 is missing, 300 corrupt, 400 a 16-bit PNG; color0 300 is a grey PNG.
std::string MakeSemanticMav0(const std::string& dir) {
  const std::string mav0 = dir + "/mav0";
  std::string imu = "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n";
  for (int t = 50; t <= 450; t += 50) imu += std::to_string(t) + ",0,0,0,0,0,9.81\n";
  WriteText(mav0 + "/imu0/data.csv", imu);
  for (const char* cam : {"cam0", "cam1"}) {
    WriteText(mav0 + "/" + cam + "/data.csv", "#timestamp [ns],filename\n100,100.png\n");
    WritePng(mav0 + "/" + cam + "/data/100.png", Labels(0));
  }
  const std::string rows =
      "#timestamp [ns],filename\n100,100.png\n200,200.png\n300,300.png\n400,400.png\n";
  WriteText(mav0 + "/label0/data.csv", rows);
  WriteText(mav0 + "/label0/sensor.yaml", std::string(kCameraYaml) + "label_image: true\n");
  WritePng(mav0 + "/label0/data/100.png", Labels(1));
  WriteText(mav0 + "/label0/data/300.png", "not a png");
  WritePng(mav0 + "/label0/data/400.png", cv::Mat(2, 3, CV_16UC1, cv::Scalar(1000)));
  WriteText(mav0 + "/color0/data.csv", rows);
  WriteText(mav0 + "/color0/sensor.yaml", std::string(kCameraYaml) + "color_image: true\n");
  for (const char* name : {"100.png", "200.png", "400.png"}) {
    WritePng(mav0 + "/color0/data/" + name, RedBlue());
  }
  WritePng(mav0 + "/color0/data/300.png", Labels(0));
  return mav0;
}

TEST(SemanticImageIo, LabelPixelsRoundTripAndWrongFormatsAreRejected) {
  const std::string dir = test::MakeTempDir("semantic_label_io");
  WritePng(dir + "/labels.png", Labels(3));
  const core::LabelImage image = ReadLabelImage(dir + "/labels.png", 42);
  EXPECT_EQ(image.stamp_ns, 42);
  EXPECT_EQ(image.path, dir + "/labels.png");
  ASSERT_EQ(image.labels.width, 3);
  ASSERT_EQ(image.labels.height, 2);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(image.labels.at(r, c), 10 * r + c + 3);
  }

  WritePng(dir + "/deep.png", cv::Mat(2, 3, CV_16UC1, cv::Scalar(7)));
  WritePng(dir + "/colour.png", RedBlue());
  WriteText(dir + "/corrupt.png", "\x89PNG garbage");
  for (const char* name : {"deep.png", "colour.png", "corrupt.png"}) {
    const auto e = Catch([&] { ReadLabelImage(dir + "/" + name); });
    EXPECT_EQ(e.kind(), core::ErrorKind::kInput) << name;
    EXPECT_EQ(e.location().file, dir + "/" + name);
  }
  EXPECT_NE(Catch([&] { ReadLabelImage(dir + "/deep.png"); }).message().find("16-bit"),
            std::string::npos);
  const auto missing = Catch([&] { ReadLabelImage(dir + "/missing.png"); });
  EXPECT_EQ(missing.kind(), core::ErrorKind::kNotFound);
  EXPECT_EQ(missing.location().file, dir + "/missing.png");
}

TEST(SemanticImageIo, ColourImagesComeOutAsRgb) {
  const std::string dir = test::MakeTempDir("semantic_color_io");
  WritePng(dir + "/rb.png", RedBlue());
  const core::ColorImage image = ReadColorImage(dir + "/rb.png", 7);
  EXPECT_EQ(image.stamp_ns, 7);
  ASSERT_EQ(image.width, 2);
  ASSERT_EQ(image.height, 1);
  EXPECT_EQ(image.rgb, (std::vector<std::uint8_t>{255, 0, 0, 0, 0, 255}));

  cv::Mat bgra(1, 1, CV_8UC4, cv::Scalar(10, 20, 30, 128));  // B, G, R, A
  WritePng(dir + "/alpha.png", bgra);
  EXPECT_EQ(ReadColorImage(dir + "/alpha.png").rgb, (std::vector<std::uint8_t>{30, 20, 10}));

  WritePng(dir + "/grey.png", Labels(0));
  WritePng(dir + "/deep.png", cv::Mat(1, 1, CV_16UC3, cv::Scalar(1, 2, 3)));
  for (const char* name : {"grey.png", "deep.png"}) {
    const auto e = Catch([&] { ReadColorImage(dir + "/" + name); });
    EXPECT_EQ(e.kind(), core::ErrorKind::kInput) << name;
    EXPECT_EQ(e.location().file, dir + "/" + name);
  }
}

TEST(SemanticImageStreams, InterleavedInStampOrderAndBadFramesSkipped) {
  const std::string dir = test::MakeTempDir("semantic_streams");
  const std::string mav0 = MakeSemanticMav0(dir);
  DatasetOptions options;
  options.labels = true;
  options.color = true;
  auto logger = std::make_shared<core::MemoryLogger>();
  auto source = OpenDataset(dir, options, logger);
  std::vector<std::string> seen;
  std::vector<std::shared_ptr<const core::LabelImage>> labels;
  std::vector<std::shared_ptr<const core::ColorImage>> colors;
  while (auto m = source->Next()) {
    seen.push_back(std::string(core::KindOf(*m)) + "@" + std::to_string(core::StampOf(*m)));
    if (const auto* l = std::get_if<std::shared_ptr<const core::LabelImage>>(&*m)) {
      labels.push_back(*l);
    }
    if (const auto* c = std::get_if<std::shared_ptr<const core::ColorImage>>(&*m)) {
      colors.push_back(*c);
    }
  }
  // At equal stamps: IMU, stereo, label, colour.
  EXPECT_EQ(seen,
            (std::vector<std::string>{"imu@50", "imu@100", "stereo@100", "label@100", "color@100",
                                      "imu@150", "imu@200", "color@200", "imu@250", "imu@300",
                                      "imu@350", "imu@400", "color@400", "imu@450"}));
  ASSERT_EQ(labels.size(), 1u);
  EXPECT_EQ(labels[0]->path, mav0 + "/label0/data/100.png");
  ASSERT_EQ(labels[0]->labels.width, 3);
  EXPECT_EQ(labels[0]->labels.at(1, 2), 13);
  ASSERT_EQ(colors.size(), 3u);
  EXPECT_EQ(colors[0]->rgb, (std::vector<std::uint8_t>{255, 0, 0, 0, 0, 255}));
  EXPECT_EQ(colors[1]->stamp_ns, 200);

  const auto warned = [&](const std::string& file, const char* stamp) {
    for (const auto& r : logger->records()) {
      if (r.level >= core::LogLevel::kWarning && r.message.find(file) != std::string::npos &&
          r.message.find(stamp) != std::string::npos) {
        return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(warned(mav0 + "/label0/data/200.png", "200 ns"));
  EXPECT_TRUE(warned(mav0 + "/label0/data/300.png", "300 ns"));
  EXPECT_TRUE(warned(mav0 + "/label0/data/400.png", "400 ns"));
  EXPECT_TRUE(logger->Contains("16-bit", core::LogLevel::kWarning));
  EXPECT_TRUE(warned(mav0 + "/color0/data/300.png", "300 ns"));
  EXPECT_EQ(logger->Count(core::LogLevel::kWarning), 4u);
}

TEST(SemanticImageStreams, OffByDefaultPathsOnlyWithoutDecodingAndRequiredWhenAsked) {
  const std::string dir = test::MakeTempDir("semantic_options");
  const std::string mav0 = MakeSemanticMav0(dir);
  // Defaults: runs that do not ask for them see no label or colour images.
  auto plain = OpenDataset(dir);
  while (auto m = plain->Next()) {
    EXPECT_NE(std::string(core::KindOf(*m)), "label");
    EXPECT_NE(std::string(core::KindOf(*m)), "color");
  }

  // decode_images false: every row becomes a frame with its path and no pixels.
  DatasetOptions fast;
  fast.labels = true;
  fast.color = true;
  fast.decode_images = false;
  auto logger = std::make_shared<core::MemoryLogger>();
  auto source = OpenDataset(dir, fast, logger);
  std::size_t n_labels = 0, n_colors = 0;
  while (auto m = source->Next()) {
    if (const auto* l = std::get_if<std::shared_ptr<const core::LabelImage>>(&*m)) {
      EXPECT_TRUE((*l)->labels.empty());
      EXPECT_EQ((*l)->path, mav0 + "/label0/data/" + std::to_string((*l)->stamp_ns) + ".png");
      ++n_labels;
    } else if (const auto* c = std::get_if<std::shared_ptr<const core::ColorImage>>(&*m)) {
      EXPECT_TRUE((*c)->empty());
      EXPECT_FALSE((*c)->path.empty());
      ++n_colors;
    }
  }
  EXPECT_EQ(n_labels, 4u);
  EXPECT_EQ(n_colors, 4u);
  EXPECT_EQ(logger->Count(core::LogLevel::kWarning), 0u);

  // Asked for and absent: kNotFound naming the missing data.csv.
  fs::remove_all(mav0 + "/label0");
  fs::remove_all(mav0 + "/color0");
  DatasetOptions labels;
  labels.labels = true;
  const auto e = Catch([&] { OpenDataset(dir, labels); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kNotFound);
  EXPECT_EQ(e.location().file, mav0 + "/label0/data.csv");
  DatasetOptions color;
  color.color = true;
  const auto c = Catch([&] { OpenDataset(dir, color); });
  EXPECT_EQ(c.kind(), core::ErrorKind::kNotFound);
  EXPECT_EQ(c.location().file, mav0 + "/color0/data.csv");
}

TEST(SemanticImageStreams, CalibrationHasTheLabelAndColourCameras) {
  const std::string dir = test::MakeTempDir("semantic_calibration");
  const std::string mav0 = MakeSemanticMav0(dir);
  WriteText(mav0 + "/cam0/sensor.yaml", kCameraYaml);
  const DatasetInfo info = InspectDataset(dir);
  EXPECT_TRUE(info.has_labels);
  EXPECT_TRUE(info.has_color);
  EXPECT_EQ(info.counts.at("label"), 4u);
  EXPECT_EQ(info.counts.at("color"), 4u);
  const auto& rig = info.calibration;
  for (const char* name : {"cam0", "label0", "color0"}) {
    ASSERT_EQ(rig.cameras.count(name), 1u) << name;
    const core::CameraIntrinsics& k = rig.cameras.at(name);
    EXPECT_DOUBLE_EQ(k.fx, 300.5) << name;
    EXPECT_DOUBLE_EQ(k.fy, 301.5) << name;
    EXPECT_DOUBLE_EQ(k.cx, 1.5) << name;
    EXPECT_DOUBLE_EQ(k.cy, 1.0) << name;
    EXPECT_EQ(k.width, 3) << name;
    EXPECT_EQ(k.height, 2) << name;
    EXPECT_EQ(k.distortion_model, core::DistortionModel::kRadialTangential) << name;
    EXPECT_EQ(k.distortion_coefficients, (std::vector<double>{0.1, -0.2, 0.001, 0.002})) << name;
    const auto T = rig.BodySensor(name);
    ASSERT_TRUE(T.has_value()) << name;
    EXPECT_DOUBLE_EQ(T->translation.x(), 0.25) << name;
    EXPECT_DOUBLE_EQ(T->translation.y(), -0.5) << name;
    EXPECT_DOUBLE_EQ(T->translation.z(), 0.125) << name;
  }
  EXPECT_EQ(rig.cameras.count("cam1"), 0u);  // cam1 has no sensor.yaml here
  EXPECT_FALSE(rig.stereo.has_value());

  // A malformed label0/sensor.yaml is an error naming it, as for the cameras.
  WriteText(mav0 + "/label0/sensor.yaml", "%YAML:1.0\nintrinsics: [1, 2]\n");
  const auto e = Catch([&] { InspectDataset(dir); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, mav0 + "/label0/sensor.yaml");
}

TEST(SemanticImageStreams, StreamsDirectlyRespectStampOrder) {
  const std::string dir = test::MakeTempDir("semantic_stamps");
  WritePng(dir + "/data/a.png", Labels(0));
  WriteText(dir + "/data.csv", "#timestamp [ns],filename\n100,a.png\n100,a.png\n50,a.png\n");
  auto logger = std::make_shared<core::MemoryLogger>();
  auto stream = OpenAslLabelStream(dir + "/data.csv", dir + "/data", true, logger);
  EXPECT_EQ(stream->SizeHint(), 3u);
  std::vector<core::Timestamp> stamps;
  while (stream->PeekStamp()) {
    if (auto m = stream->Take()) stamps.push_back(core::StampOf(*m));
  }
  EXPECT_EQ(stamps, (std::vector<core::Timestamp>{100}));
  EXPECT_TRUE(logger->Contains("data.csv:3: duplicated stamp", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains("data.csv:4: backward stamp", core::LogLevel::kWarning));
}

}  // namespace
}  // namespace fieldslam::io
