// Tests io/kitti_source.hpp: the real sequence 06 excerpt and generated bad sequences.
#include "io/kitti_source.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/dataset.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

using test::Catch;
using test::WriteBytes;
namespace fs = std::filesystem;

std::string Floats(const std::vector<float>& v) {
  std::string bytes(v.size() * 4, '\0');
  std::memcpy(bytes.data(), v.data(), bytes.size());
  return bytes;
}

std::vector<core::Measurement> Drain(MeasurementSource& source) {
  std::vector<core::Measurement> out;
  while (auto m = source.Next()) out.push_back(*m);
  return out;
}

const char* kCalib =
    "P0: 7.0e+02 0 6.0e+02 0 0 7.0e+02 1.8e+02 0 0 0 1 0\n"
    "P1: 7.0e+02 0 6.0e+02 -3.5e+02 0 7.0e+02 1.8e+02 0 0 0 1 0\n"
    "P2: 7.0e+02 0 6.0e+02 4.5e+01 0 7.0e+02 1.8e+02 0 0 0 1 0\n"
    "P3: 7.0e+02 0 6.0e+02 -3.3e+02 0 7.0e+02 1.8e+02 0 0 0 1 0\n"
    "Tr: 0 -1 0 0 0 0 -1 -0.08 1 0 0 -0.27 \n";

// A small sequence folder <dir>/sequences/00 with `frames` scans and (when the shared data is
// there) real PNG pairs copied from kitti06_stereo.
std::string MakeSequence(const std::string& dir, int frames, bool images) {
  const fs::path seq = fs::path(dir) / "sequences" / "00";
  fs::create_directories(seq / "velodyne");
  WriteBytes((seq / "calib.txt").string(), kCalib);
  for (int i = 0; i < frames; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06d", i);
    const float f = static_cast<float>(i);
    WriteBytes((seq / "velodyne" / (std::string(name) + ".bin")).string(),
               Floats({f, 1, 2, 0.5f, f, 3, 4, 0.25f}));
    if (images) {
      fs::create_directories(seq / "image_0");
      fs::create_directories(seq / "image_1");
      const std::string src =
          test::SharedDataPath("kitti06_stereo/sequences/06/image_0/000000.png");
      const std::string src1 =
          test::SharedDataPath("kitti06_stereo/sequences/06/image_1/000000.png");
      fs::copy_file(src, seq / "image_0" / (std::string(name) + ".png"));
      fs::copy_file(src1, seq / "image_1" / (std::string(name) + ".png"));
    }
  }
  return seq.string();
}

TEST(KittiSource, Sequence06StereoWithIndexTime) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo");
  const std::string root = test::SharedDataPath("kitti06_stereo");
  auto logger = std::make_shared<core::MemoryLogger>();
  auto source = OpenDataset(root, {}, logger);
  EXPECT_EQ(source->SizeHint(), 51u);
  const auto all = Drain(*source);
  ASSERT_EQ(all.size(), 51u);
  for (std::size_t i = 0; i < all.size(); ++i) {
    ASSERT_STREQ(core::KindOf(all[i]), "stereo");
    const auto& frame = *std::get<std::shared_ptr<const core::StereoFrame>>(all[i]);
    EXPECT_EQ(frame.index, static_cast<std::int64_t>(i));
    EXPECT_EQ(frame.stamp_ns, static_cast<core::Timestamp>(i) * 100'000'000);  // 10 Hz
    EXPECT_EQ(frame.left.width, 1226);
    EXPECT_EQ(frame.left.height, 370);
    EXPECT_EQ(frame.right.width, 1226);
    EXPECT_EQ(frame.right.height, 370);
    EXPECT_EQ(frame.left.pixels.size(), 1226u * 370u);
  }
  EXPECT_TRUE(logger->Contains("no times.txt", core::LogLevel::kWarning));

  // Baseline from calib.txt, computed here from the P1 row independently of the reader.
  std::ifstream calib(root + "/sequences/06/calib.txt");
  std::string line;
  double p1_00 = 0, p1_03 = 0;
  while (std::getline(calib, line)) {
    if (line.rfind("P1:", 0) == 0) {
      std::istringstream in(line.substr(3));
      double v[4];
      in >> v[0] >> v[1] >> v[2] >> v[3];
      p1_00 = v[0];
      p1_03 = v[3];
    }
  }
  const double expected_baseline = -p1_03 / p1_00;
  EXPECT_NEAR(expected_baseline, 0.537, 0.001);
  const DatasetInfo info = InspectDataset(root);
  EXPECT_EQ(info.format, "kitti");
  ASSERT_TRUE(info.calibration.stereo.has_value());
  EXPECT_NEAR(info.calibration.stereo->Baseline(), expected_baseline, 1e-9);
  EXPECT_NEAR(info.calibration.stereo->T_left_right.translation.x(), expected_baseline, 1e-9);
  EXPECT_TRUE(info.calibration.stereo->rectified);
  EXPECT_EQ(info.calibration.stereo->left.width, 1226);
  EXPECT_EQ(info.calibration.stereo->left.height, 370);
  EXPECT_DOUBLE_EQ(info.calibration.stereo->left.fx, p1_00);
  EXPECT_TRUE(info.has_stereo);
  EXPECT_FALSE(info.has_lidar);
  EXPECT_FALSE(info.has_times);
  EXPECT_EQ(info.counts.at("stereo"), 51u);
  EXPECT_EQ(fs::path(info.ground_truth_path), fs::path(root) / "poses" / "06.txt");
  EXPECT_EQ(info.ground_truth_format, "kitti");
  // The sequence folder itself opens the same way.
  EXPECT_EQ(InspectDataset(root + "/sequences/06").path, info.path);
}

TEST(KittiSource, CalibrationRowsAndErrors) {
  const std::string dir = test::MakeTempDir("kitti_calib");
  const std::string path = dir + "/calib.txt";
  WriteBytes(path, kCalib);
  const KittiCalibration calib = ReadKittiCalibration(path);
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(calib.P[k].has_value());
  ASSERT_TRUE(calib.Tr.has_value());
  const auto rig = ToRigCalibration(calib, 100, 50);
  EXPECT_NEAR(rig.stereo->Baseline(), 0.5, 1e-12);
  ASSERT_TRUE(rig.BodySensor("velodyne").has_value());
  EXPECT_NEAR(rig.BodySensor("velodyne")->translation.z(), -0.27, 1e-12);

  WriteBytes(path, std::string("P0: 1 0 0 0 0 1 0 0 0 0 1 0\nP1: 1 2 3\n"));
  const auto e = Catch([&] { ReadKittiCalibration(path); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, path);
  EXPECT_EQ(e.location().line, 2);
  EXPECT_NE(e.message().find("expected 12"), std::string::npos);
  WriteBytes(path, std::string("P0: 1 0 0 0 0 1 0 0 0 0 1 zero\n"));
  EXPECT_EQ(Catch([&] { ReadKittiCalibration(path); }).location().line, 1);
  EXPECT_EQ(Catch([&] { ReadKittiCalibration(dir + "/missing.txt"); }).kind(),
            core::ErrorKind::kNotFound);
}

TEST(KittiSource, TimesFileWithDuplicateAndBackwardStamps) {
  const std::string dir = test::MakeTempDir("kitti_times");
  const std::string seq = MakeSequence(dir, 5, false);
  WriteBytes(seq + "/times.txt", "0.0\n0.1\n0.1\n0.05\n0.4\n");
  auto logger = std::make_shared<core::MemoryLogger>();
  auto source = OpenDataset(dir, {}, logger);
  const auto all = Drain(*source);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(core::StampOf(all[0]), 0);
  EXPECT_EQ(core::StampOf(all[1]), 100'000'000);
  EXPECT_EQ(core::StampOf(all[2]), 400'000'000);
  const auto& scan = *std::get<std::shared_ptr<const core::LidarScan>>(all[2]);
  EXPECT_EQ(scan.points.size(), 2u);
  EXPECT_EQ(scan.points[0].position.x(), 4.0f);  // frame 4
  EXPECT_FALSE(scan.has_point_time);
  EXPECT_TRUE(logger->Contains(seq + "/times.txt:3: duplicated", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains(seq + "/times.txt:4: backward", core::LogLevel::kWarning));
}

TEST(KittiSource, TruncatedScanIsAnErrorNamingFileAndByte) {
  const std::string dir = test::MakeTempDir("kitti_truncated");
  const std::string seq = MakeSequence(dir, 3, false);
  const std::string bad = seq + "/velodyne/000001.bin";
  WriteBytes(bad, Floats({1, 2, 3, 4, 5, 6}));  // 24 bytes: 1.5 points
  auto source = OpenDataset(seq);
  ASSERT_TRUE(source->Next().has_value());
  const auto e = Catch([&] { source->Next(); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, bad);
  EXPECT_EQ(e.location().byte_offset, 16);
}

TEST(KittiSource, NonFinitePointsAreDroppedWithACountPerScan) {
  const std::string dir = test::MakeTempDir("kitti_nan");
  const std::string seq = MakeSequence(dir, 2, false);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  WriteBytes(seq + "/velodyne/000001.bin", Floats({nan, 1, 2, 0, 1, 2, 3, 0, 4, 5, nan, 0}));
  auto logger = std::make_shared<core::MemoryLogger>();
  auto source = OpenDataset(seq, {}, logger);
  const auto all = Drain(*source);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(std::get<std::shared_ptr<const core::LidarScan>>(all[1])->points.size(), 1u);
  EXPECT_TRUE(logger->Contains("000001.bin: dropped 2 of 3", core::LogLevel::kWarning));
}

TEST(KittiSource, ACalibrationWithoutTrBesideScansIsReported) {
  const std::string dir = test::MakeTempDir("kitti_no_tr");
  const std::string seq = MakeSequence(dir, 1, false);
  auto with_tr = std::make_shared<core::MemoryLogger>();
  Drain(*OpenDataset(seq, {}, with_tr));
  EXPECT_FALSE(with_tr->Contains("no Tr", core::LogLevel::kWarning));
  std::string calib = kCalib;
  calib = calib.substr(0, calib.find("Tr:"));
  WriteBytes(seq + "/calib.txt", calib);
  auto logger = std::make_shared<core::MemoryLogger>();
  Drain(*OpenDataset(seq, {}, logger));
  EXPECT_TRUE(logger->Contains("calib.txt: no Tr", core::LogLevel::kWarning));
}

TEST(KittiSource, LidarBeforeStereoAtEqualStampsAndCorruptImagesSkipped) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo");
  const std::string dir = test::MakeTempDir("kitti_images");
  const std::string seq = MakeSequence(dir, 3, true);
  const std::string corrupt = seq + "/image_1/000001.png";
  fs::remove(corrupt);
  WriteBytes(corrupt, "\x89PNG\r\n\x1a\n not really a png");
  auto logger = std::make_shared<core::MemoryLogger>();
  DatasetOptions options;
  options.kitti.scan_rate_hz = 20.0;
  auto source = OpenDataset(dir, options, logger);
  EXPECT_EQ(source->SizeHint(), 6u);
  const auto all = Drain(*source);
  ASSERT_EQ(all.size(), 5u);
  const char* kinds[] = {"lidar", "stereo", "lidar", "lidar", "stereo"};
  const core::Timestamp stamps[] = {0, 0, 50'000'000, 100'000'000, 100'000'000};
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_STREQ(core::KindOf(all[i]), kinds[i]) << i;
    EXPECT_EQ(core::StampOf(all[i]), stamps[i]) << i;
  }
  EXPECT_TRUE(logger->Contains(corrupt + ": unreadable", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains("20 Hz", core::LogLevel::kWarning));

  // Sensor selection and the time window.
  options.stereo = false;
  options.start_s = 0.04;
  options.duration_s = 0.06;
  auto windowed = OpenDataset(dir, options);
  const auto some = Drain(*windowed);
  ASSERT_EQ(some.size(), 2u);
  EXPECT_EQ(core::StampOf(some[0]), 50'000'000);
  EXPECT_EQ(core::StampOf(some[1]), 100'000'000);
}

TEST(KittiSource, MissingFolderAndAmbiguousSequences) {
  const auto e = Catch([] { OpenDataset("/nonexistent/kitti"); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kNotFound);
  EXPECT_EQ(e.location().file, "/nonexistent/kitti");
  const std::string dir = test::MakeTempDir("kitti_two");
  MakeSequence(dir, 1, false);
  fs::create_directories(dir + "/sequences/01/velodyne");
  DatasetOptions options;
  options.format = "kitti";
  EXPECT_EQ(Catch([&] { OpenDataset(dir, options); }).kind(), core::ErrorKind::kConfig);
  options.kitti.sequence = "00";
  EXPECT_EQ(Drain(*OpenDataset(dir, options)).size(), 1u);
  options.kitti.sequence = "07";
  EXPECT_EQ(Catch([&] { OpenDataset(dir, options); }).kind(), core::ErrorKind::kNotFound);
}

}  // namespace
}  // namespace fieldslam::io
