// Tests io/kitti_bin_io.hpp and the by-extension entry points of io/point_cloud_io.hpp.
#include "io/kitti_bin_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

using test::Slurp;
using test::WriteBytes;

std::string Floats(const std::vector<float>& v) {
  std::string bytes(v.size() * 4, '\0');
  std::memcpy(bytes.data(), v.data(), bytes.size());
  return bytes;
}

TEST(KittiBinIo, RealScansMatchTheRawFloats) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti_scans");
  for (int k = 0; k < 6; ++k) {
    const std::string path = test::SharedDataPath("kitti_scans/00000" + std::to_string(k) + ".bin");
    const std::string raw = Slurp(path);
    const auto size = std::filesystem::file_size(path);
    ASSERT_EQ(size % 16, 0u) << path;
    const PointCloudReadResult r = ReadKittiBin(path);
    EXPECT_EQ(r.points_in_file, size / 16) << path;
    EXPECT_EQ(r.dropped_non_finite, 0u);
    ASSERT_EQ(r.scan.points.size(), size / 16) << path;
    EXPECT_FALSE(r.scan.has_point_time);
    EXPECT_FALSE(r.scan.has_ring);
    EXPECT_EQ(r.scan.source, path);
    for (std::size_t i = 0; i < r.scan.points.size(); ++i) {
      float v[4];
      std::memcpy(v, raw.data() + 16 * i, 16);
      const auto& p = r.scan.points[i];
      ASSERT_EQ(p.position.x(), v[0]) << path << " point " << i;
      ASSERT_EQ(p.position.y(), v[1]);
      ASSERT_EQ(p.position.z(), v[2]);
      ASSERT_EQ(p.intensity, v[3]);
    }
  }
}

TEST(KittiBinIo, TruncatedFileNamesFileAndByteOffset) {
  const std::string dir = test::MakeTempDir("kitti_bin");
  const std::string path = dir + "/000000.bin";
  WriteBytes(path, Floats({1, 2, 3, 0.5f, 4, 5, 6, 0.25f, 7, 8, 9, 1}) + std::string(5, 'x'));
  try {
    ReadKittiBin(path);
    FAIL() << "expected an error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
    EXPECT_EQ(e.location().file, path);
    ASSERT_TRUE(e.location().byte_offset.has_value());
    EXPECT_EQ(*e.location().byte_offset, 48);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("byte 48"), std::string::npos);
  }
}

TEST(KittiBinIo, AnEmptyFileIsAnEmptyScanWithAWarning) {
  const std::string dir = test::MakeTempDir("kitti_bin_empty");
  const std::string path = dir + "/000000.bin";
  WriteBytes(path, "");
  auto logger = std::make_shared<core::MemoryLogger>();
  PointCloudReadOptions options;
  options.logger = logger;
  EXPECT_TRUE(ReadKittiBin(path, options).scan.points.empty());
  EXPECT_TRUE(logger->Contains("000000.bin: empty scan file", core::LogLevel::kWarning));
}

TEST(KittiBinIo, NonFinitePointsAreDroppedAndCounted) {
  const std::string dir = test::MakeTempDir("kitti_bin");
  const std::string path = dir + "/nan.bin";
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  WriteBytes(path, Floats({1, 2, 3, 0.5f, nan, 5, 6, 0, 7, inf, 9, 1, 10, 11, 12, 0.75f}));
  auto logger = std::make_shared<core::MemoryLogger>();
  PointCloudReadOptions options;
  options.logger = logger;
  const auto r = ReadKittiBin(path, options);
  EXPECT_EQ(r.points_in_file, 4u);
  EXPECT_EQ(r.dropped_non_finite, 2u);
  ASSERT_EQ(r.scan.points.size(), 2u);
  EXPECT_EQ(r.scan.points[1].position.x(), 10.0f);
  EXPECT_TRUE(logger->Contains("dropped 2 of 4", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains(path, core::LogLevel::kWarning));
}

TEST(KittiBinIo, RoundTripThroughWritePointCloud) {
  const std::string dir = test::MakeTempDir("kitti_bin");
  core::LidarScan scan;
  for (int i = 0; i < 100; ++i) {
    core::LidarPoint p;
    p.position =
        Eigen::Vector3f(0.1f * static_cast<float>(i), -2.5f, 1e-3f * static_cast<float>(i));
    p.intensity = static_cast<float>(i) / 100.0f;
    scan.points.push_back(p);
  }
  const std::string path = dir + "/scan.bin";
  WritePointCloud(path, scan);
  EXPECT_EQ(std::filesystem::file_size(path), 1600u);
  const auto r = ReadPointCloud(path);
  ASSERT_EQ(r.scan.points.size(), scan.points.size());
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    EXPECT_EQ(r.scan.points[i].position, scan.points[i].position);
    EXPECT_EQ(r.scan.points[i].intensity, scan.points[i].intensity);
  }
  // Nothing but the target is left in the folder (the temporary file was renamed).
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1u);
}

TEST(KittiBinIo, MissingFileAndUnknownExtension) {
  try {
    ReadKittiBin("/nonexistent/000000.bin");
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kNotFound);
    EXPECT_EQ(e.location().file, "/nonexistent/000000.bin");
  }
  try {
    ReadPointCloud("/tmp/cloud.xyz");
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kInvalidArgument);
  }
}

}  // namespace
}  // namespace fieldslam::io
