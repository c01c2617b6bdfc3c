// Tests io/pcd_io.hpp: the real Ouster frames, every encoding, and lying or truncated files.
#include "io/pcd_io.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

using test::Catch;
using test::Slurp;
using test::WriteBytes;

// The value of a header keyword, read independently of the reader.
std::string HeaderValue(const std::string& bytes, const std::string& key) {
  std::istringstream in(bytes);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + " ", 0) == 0) return line.substr(key.size() + 1);
    if (line.rfind("DATA", 0) == 0) break;
  }
  return "";
}

core::LidarScan TestScan(bool ring, bool time) {
  core::LidarScan scan;
  scan.stamp_ns = 1'403'715'273'262'142'976;
  scan.has_ring = ring;
  scan.has_point_time = time;
  for (int i = 0; i < 257; ++i) {
    core::LidarPoint p;
    p.position = Eigen::Vector3f(0.25f * static_cast<float>(i), std::sin(static_cast<float>(i)),
                                 -3.0f + 1e-4f * static_cast<float>(i));
    p.intensity = static_cast<float>(i % 17);
    p.ring = static_cast<std::uint16_t>(i % 128);
    p.time_offset_ns = 390'625 * i;  // up to 0.1 s
    scan.points.push_back(p);
  }
  return scan;
}

TEST(PcdIo, OusterFramesHaveHeaderCountsAndSweepTimes) {
  FIELDSLAM_REQUIRE_SHARED_DATA("ouster_moving");
  for (int k = 0; k < 3; ++k) {
    const std::string path =
        test::SharedDataPath("ouster_moving/frame_00000" + std::to_string(k) + ".pcd");
    const std::string bytes = Slurp(path);
    const auto points = core::ParseInt(HeaderValue(bytes, "POINTS"));
    ASSERT_TRUE(points.has_value()) << path;
    auto logger = std::make_shared<core::MemoryLogger>();
    PointCloudReadOptions options;
    options.logger = logger;
    const auto r = ReadPcd(path, options);
    EXPECT_EQ(r.encoding, "binary");
    EXPECT_EQ(r.points_in_file, static_cast<std::size_t>(*points));
    EXPECT_EQ(r.scan.points.size() + r.dropped_non_finite, r.points_in_file);
    ASSERT_TRUE(r.scan.has_point_time);
    ASSERT_TRUE(r.scan.has_ring);
    // t is float64 seconds of sensor time: the stamp is the sweep start, about 991.6 s.
    EXPECT_GT(r.scan.stamp_ns, 900 * core::kNanosPerSecond);
    std::int32_t previous = 0, max_offset = 0;
    std::uint16_t max_ring = 0;
    for (const auto& p : r.scan.points) {
      ASSERT_GE(p.time_offset_ns, previous) << "per-point time not monotone in " << path;
      previous = p.time_offset_ns;
      max_offset = std::max(max_offset, p.time_offset_ns);
      max_ring = std::max(max_ring, p.ring);
    }
    EXPECT_GE(max_offset, 50'000'000) << "a 10 Hz sweep lasts about 0.1 s";
    EXPECT_LE(max_offset, 100'000'000);
    EXPECT_LT(max_ring, 128);
    // The first point equals the raw bytes after the header.
    const std::size_t data = bytes.find("DATA binary\n") + 12;
    float xyz[3];
    std::memcpy(xyz, bytes.data() + data, 12);
    if (std::isfinite(xyz[0])) {
      EXPECT_EQ(r.scan.points[0].position.x(), xyz[0]);
    }
  }
}

class PcdRoundTrip : public ::testing::TestWithParam<PcdEncoding> {};

TEST_P(PcdRoundTrip, WriteThenReadGivesTheScan) {
  const std::string dir = test::MakeTempDir("pcd_round_trip");
  for (const bool extras : {false, true}) {
    const core::LidarScan scan = TestScan(extras, extras);
    const std::string path = dir + "/cloud.pcd";
    WritePcd(path, scan, GetParam());
    const auto r = ReadPcd(path);
    ASSERT_EQ(r.scan.points.size(), scan.points.size());
    EXPECT_EQ(r.scan.has_ring, extras);
    EXPECT_EQ(r.scan.has_point_time, extras);
    if (extras) {
      EXPECT_NEAR(static_cast<double>(r.scan.stamp_ns - scan.stamp_ns), 0.0, 1000.0);
    }
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      EXPECT_EQ(r.scan.points[i].position, scan.points[i].position) << i;
      EXPECT_EQ(r.scan.points[i].intensity, scan.points[i].intensity);
      if (extras) {
        EXPECT_EQ(r.scan.points[i].ring, scan.points[i].ring);
        // float64 seconds of a Unix-time stamp resolve about 0.2 us.
        EXPECT_NEAR(r.scan.points[i].time_offset_ns, scan.points[i].time_offset_ns, 1000);
      }
    }
  }
}

std::string PcdEncodingName(const ::testing::TestParamInfo<PcdEncoding>& info) {
  static const char* const kNames[] = {"ascii", "binary", "binary_compressed"};
  return kNames[static_cast<int>(info.param)];
}

INSTANTIATE_TEST_SUITE_P(Encodings, PcdRoundTrip,
                         ::testing::Values(PcdEncoding::kAscii, PcdEncoding::kBinary,
                                           PcdEncoding::kBinaryCompressed),
                         PcdEncodingName);

const char* kHeader =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

TEST(PcdIo, PointsDisagreeingWithWidthTimesHeight) {
  const std::string text =
      std::string(kHeader) + "WIDTH 5\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 10\nDATA ascii\n";
  const auto e = Catch([&] { ParsePcd(text, "lying.pcd"); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, "lying.pcd");
  EXPECT_EQ(e.location().line, 10);
  EXPECT_NE(e.message().find("POINTS 10"), std::string::npos);
}

TEST(PcdIo, BinaryDataShorterThanTheHeaderPromises) {
  const std::string dir = test::MakeTempDir("pcd_bad");
  const std::string path = dir + "/short.pcd";
  const std::string header = std::string(kHeader) + "WIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA binary\n";
  WriteBytes(path, header + std::string(5 * 12 + 7, '\0'));
  const auto e = Catch([&] { ReadPcd(path); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, path);
  ASSERT_TRUE(e.location().byte_offset.has_value());
  EXPECT_EQ(*e.location().byte_offset, static_cast<std::int64_t>(header.size() + 67));
  EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
}

TEST(PcdIo, AsciiDataShorterThanTheHeaderPromises) {
  const std::string text =
      std::string(kHeader) + "WIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\n4 5 6\n";
  const auto e = Catch([&] { ParsePcd(text, "short.pcd"); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().line, 12);
  EXPECT_NE(e.message().find("promises 3"), std::string::npos);
}

TEST(PcdIo, UnknownTypeOrSizeNamesTheLine) {
  const std::string text =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 2\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  const auto e = Catch([&] { ParsePcd(text, "type.pcd"); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().line, 4);
  const std::string text2 =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  EXPECT_EQ(Catch([&] { ParsePcd(text2, "type.pcd"); }).location().line, 4);
  const std::string text3 =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  EXPECT_EQ(Catch([&] { ParsePcd(text3, "size.pcd"); }).location().line, 3);
  const std::string no_data = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n";
  EXPECT_EQ(Catch([&] { ParsePcd(no_data, "nodata.pcd"); }).kind(), core::ErrorKind::kInput);
  const std::string no_z =
      "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2\n";
  EXPECT_EQ(Catch([&] { ParsePcd(no_z, "noz.pcd"); }).location().line, 2);
}

TEST(PcdIo, TruncatedBinaryCompressed) {
  const std::string dir = test::MakeTempDir("pcd_bad");
  const std::string full = EncodePcd(TestScan(true, true), PcdEncoding::kBinaryCompressed);
  const std::string path = dir + "/truncated.pcd";
  WriteBytes(path, full.substr(0, full.size() - 100));
  const auto e = Catch([&] { ReadPcd(path); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, path);
  ASSERT_TRUE(e.location().byte_offset.has_value());
  EXPECT_EQ(*e.location().byte_offset, static_cast<std::int64_t>(full.size() - 100));
  EXPECT_NE(e.message().find("truncated"), std::string::npos);

  // Cut inside the 8-byte size header.
  const std::size_t data = full.find("DATA binary_compressed\n") + 23;
  WriteBytes(path, full.substr(0, data + 5));
  EXPECT_EQ(Catch([&] { ReadPcd(path); }).location().byte_offset,
            static_cast<std::int64_t>(data + 5));

  // Corrupt LZF payload of the right length.
  std::string corrupt = full;
  for (std::size_t k = data + 8; k < corrupt.size(); ++k) corrupt[k] = static_cast<char>(0xff);
  WriteBytes(path, corrupt);
  const auto c = Catch([&] { ReadPcd(path); });
  EXPECT_EQ(c.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(c.location().file, path);
}

TEST(PcdIo, NonFiniteAsciiPointsAreDroppedAndCounted) {
  const std::string text =
      std::string(kHeader) +
      "WIDTH 4\nHEIGHT 1\nPOINTS 4\nDATA ascii\n1 2 3\nnan 2 3\n4 inf 6\n7 8 9\n";
  auto logger = std::make_shared<core::MemoryLogger>();
  PointCloudReadOptions options;
  options.logger = logger;
  const auto r = ParsePcd(text, "nan.pcd", options);
  EXPECT_EQ(r.points_in_file, 4u);
  EXPECT_EQ(r.dropped_non_finite, 2u);
  ASSERT_EQ(r.scan.points.size(), 2u);
  EXPECT_EQ(r.scan.points[1].position.z(), 9.0f);
  EXPECT_TRUE(logger->Contains("nan.pcd: dropped 2 of 4", core::LogLevel::kWarning));
}

TEST(PcdIo, IntegerTimeIsNanosecondsAndPaddingFieldsAreSkipped) {
  // Ouster driver layout: t as uint32 ns within the sweep, with a padding field "_".
  const std::string text =
      "VERSION 0.7\nFIELDS x y z _ intensity t ring\nSIZE 4 4 4 1 4 4 2\nTYPE F F F U F U U\n"
      "COUNT 1 1 1 4 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n"
      "1 2 3 0 0 0 0 10 1000 5\n4 5 6 0 0 0 0 20 51000 6\n7 8 9 0 0 0 0 30 99000000 7\n";
  const auto r = ParsePcd(text, "ouster_driver.pcd");
  ASSERT_EQ(r.scan.points.size(), 3u);
  EXPECT_EQ(r.scan.stamp_ns, 1000);
  EXPECT_EQ(r.scan.points[1].time_offset_ns, 50000);
  EXPECT_EQ(r.scan.points[2].time_offset_ns, 99'000'000 - 1000);
  EXPECT_EQ(r.scan.points[2].ring, 7);
  EXPECT_EQ(r.scan.points[1].intensity, 20.0f);
  EXPECT_EQ(r.fields.size(), 7u);
  // Column count mismatch on a data line names it.
  const std::string bad =
      std::string(kHeader) + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5\n";
  EXPECT_EQ(Catch([&] { ParsePcd(bad, "cols.pcd"); }).location().line, 12);
}

TEST(PcdIo, ReadsBinaryCompressedWrittenByPcl) {
  const auto r = ReadPcd(test::FixturePath("io/fixtures/pcl_binary_compressed.pcd"));
  EXPECT_EQ(r.encoding, "binary_compressed");
  ASSERT_EQ(r.scan.points.size(), 200u);
  ASSERT_TRUE(r.scan.has_ring);
  ASSERT_TRUE(r.scan.has_point_time);
  EXPECT_EQ(r.scan.stamp_ns, 100 * core::kNanosPerSecond);
  for (int i = 0; i < 200; ++i) {
    const auto& p = r.scan.points[static_cast<std::size_t>(i)];
    const float f = static_cast<float>(i);
    EXPECT_EQ(p.position, Eigen::Vector3f(0.5f * f, -1.0f * f, 0.01f * f)) << i;
    EXPECT_EQ(p.intensity, static_cast<float>(i % 7));
    EXPECT_EQ(p.ring, i % 32);
    EXPECT_NEAR(p.time_offset_ns, 100'000 * i, 1);
  }
}

TEST(PcdIo, TimeSpanTooLongForASweepIsAnError) {
  const std::string text =
      "VERSION 0.7\nFIELDS x y z time\nSIZE 4 4 4 8\nTYPE F F F F\nWIDTH 2\nPOINTS 2\n"
      "DATA ascii\n1 2 3 0\n1 2 3 5.0\n";
  EXPECT_EQ(Catch([&] { ParsePcd(text, "long.pcd"); }).kind(), core::ErrorKind::kInput);
  // Integer stamps at both ends of int64: the span is still reported, not overflowed (UBSan).
  const std::string extreme =
      "VERSION 0.7\nFIELDS x y z t\nSIZE 4 4 4 8\nTYPE F F F I\nWIDTH 2\nPOINTS 2\n"
      "DATA ascii\n1 2 3 -9000000000000000000\n1 2 3 9000000000000000000\n";
  EXPECT_EQ(Catch([&] { ParsePcd(extreme, "extreme.pcd"); }).kind(), core::ErrorKind::kInput);
}

}  // namespace
}  // namespace fieldslam::io
