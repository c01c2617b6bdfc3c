// Tests io/ply_io.hpp: real CloudCompare files, every encoding, skipped elements, bad files.
#include "io/ply_io.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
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

// "element vertex N" of a header, parsed independently of the reader.
std::size_t VertexCount(const std::string& bytes) {
  const std::size_t at = bytes.find("element vertex ");
  return static_cast<std::size_t>(
      *core::ParseInt(bytes.substr(at + 15, bytes.find('\n', at) - at - 15)));
}

template <class T>
T Raw(const std::string& bytes, std::size_t offset) {
  T v;
  std::memcpy(&v, bytes.data() + offset, sizeof(T));
  return v;
}

TEST(PlyIo, RegistrationScanPair) {
  FIELDSLAM_REQUIRE_SHARED_DATA("registration_pairs/scan_pair");
  for (const char* name : {"source.ply", "target.ply"}) {
    const std::string path =
        test::SharedDataPath(std::string("registration_pairs/scan_pair/") + name);
    const std::string bytes = Slurp(path);
    const auto r = ReadPly(path);
    EXPECT_EQ(r.encoding, "binary_little_endian");
    EXPECT_EQ(r.points_in_file, VertexCount(bytes)) << path;
    EXPECT_EQ(r.scan.points.size() + r.dropped_non_finite, r.points_in_file);
    EXPECT_FALSE(r.scan.has_point_time);
    const std::size_t body = bytes.find("end_header\n") + 11;
    ASSERT_EQ(bytes.size() - body, r.points_in_file * 16);
    const std::size_t last = r.points_in_file - 1;
    EXPECT_EQ(r.scan.points.back().position.x(), Raw<float>(bytes, body + 16 * last));
    EXPECT_EQ(r.scan.points.back().position.z(), Raw<float>(bytes, body + 16 * last + 8));
    EXPECT_EQ(r.scan.points.back().intensity, Raw<float>(bytes, body + 16 * last + 12));
  }
}

TEST(PlyIo, TerrainSampleWithDoubleCoordinates) {
  FIELDSLAM_REQUIRE_SHARED_DATA("terrain/csf_sample.ply");
  const std::string path = test::SharedDataPath("terrain/csf_sample.ply");
  const std::string bytes = Slurp(path);
  const auto r = ReadPly(path);
  EXPECT_EQ(r.points_in_file, VertexCount(bytes));
  EXPECT_EQ(r.points_in_file, 100000u);
  ASSERT_EQ(r.scan.points.size(), 100000u);
  const std::size_t body = bytes.find("end_header\n") + 11;
  EXPECT_EQ(r.scan.points[0].position.x(), static_cast<float>(Raw<double>(bytes, body)));
  EXPECT_EQ(r.scan.points[0].position.y(), static_cast<float>(Raw<double>(bytes, body + 8)));
  const auto [lo, hi] = std::minmax_element(
      r.scan.points.begin(), r.scan.points.end(),
      [](const auto& a, const auto& b) { return a.position.x() < b.position.x(); });
  EXPECT_NEAR(hi->position.x() - lo->position.x(), 235.0, 15.0);  // SOURCE.md: 235 x 245 m
}

class PlyRoundTrip : public ::testing::TestWithParam<PlyEncoding> {};

TEST_P(PlyRoundTrip, WriteThenReadGivesTheScan) {
  const std::string dir = test::MakeTempDir("ply_round_trip");
  core::LidarScan scan;
  scan.stamp_ns = 12'345'678'901;
  scan.has_ring = true;
  scan.has_point_time = true;
  for (int i = 0; i < 300; ++i) {
    core::LidarPoint p;
    p.position =
        Eigen::Vector3f(0.5f * static_cast<float>(i), -1.25f, 1e-3f * static_cast<float>(i));
    p.intensity = static_cast<float>(i) * 0.1f;
    p.ring = static_cast<std::uint16_t>(i % 64);
    p.time_offset_ns = 1000 * i;
    scan.points.push_back(p);
  }
  const std::string path = dir + "/cloud.ply";
  WritePly(path, scan, GetParam());
  const auto r = ReadPly(path);
  ASSERT_EQ(r.scan.points.size(), scan.points.size());
  EXPECT_TRUE(r.scan.has_ring);
  EXPECT_TRUE(r.scan.has_point_time);
  EXPECT_NEAR(static_cast<double>(r.scan.stamp_ns - scan.stamp_ns), 0.0, 2.0);
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    EXPECT_EQ(r.scan.points[i].position, scan.points[i].position);
    EXPECT_EQ(r.scan.points[i].intensity, scan.points[i].intensity);
    EXPECT_EQ(r.scan.points[i].ring, scan.points[i].ring);
    EXPECT_NEAR(r.scan.points[i].time_offset_ns, scan.points[i].time_offset_ns, 2);
  }
}

std::string PlyEncodingName(const ::testing::TestParamInfo<PlyEncoding>& info) {
  static const char* const kNames[] = {"ascii", "binary_little_endian", "binary_big_endian"};
  return kNames[static_cast<int>(info.param)];
}

INSTANTIATE_TEST_SUITE_P(Encodings, PlyRoundTrip,
                         ::testing::Values(PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian,
                                           PlyEncoding::kBinaryBigEndian),
                         PlyEncodingName);

TEST(PlyIo, OtherElementsAndPropertiesAreSkippedInAscii) {
  const std::string text =
      "ply\nformat ascii 1.0\ncomment test\nelement camera 1\nproperty float view_x\n"
      "property list uchar int tags\nelement vertex 2\nproperty uchar red\n"
      "property double x\nproperty double y\nproperty double z\nproperty int ring\n"
      "property float time\nproperty list uchar float normals\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n"
      "0.5 2 7 8\n"
      "255 1 2 3 4 0.01 3 0 0 1\n"
      "0 4 5 6 5 0.02 0\n"
      "3 0 1 1\n";
  const auto r = ParsePly(text, "mixed.ply");
  ASSERT_EQ(r.scan.points.size(), 2u);
  EXPECT_EQ(r.scan.points[1].position, Eigen::Vector3f(4, 5, 6));
  EXPECT_TRUE(r.scan.has_ring);
  EXPECT_EQ(r.scan.points[0].ring, 4);
  // float `time` is seconds: 10 ms apart.
  EXPECT_EQ(r.scan.points[1].time_offset_ns - r.scan.points[0].time_offset_ns, 10'000'000);
}

TEST(PlyIo, OtherElementsAndListsAreSkippedInBigEndianBinary) {
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement face 2\nproperty list uchar int idx\n"
      "element vertex 2\nproperty short x\nproperty short y\nproperty short z\n"
      "property uint t\nend_header\n";
  auto be16 = [&](std::uint16_t v) {
    bytes += static_cast<char>(v >> 8);
    bytes += static_cast<char>(v & 0xff);
  };
  auto be32 = [&](std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) bytes += static_cast<char>((v >> s) & 0xff);
  };
  bytes += static_cast<char>(3);
  be32(0);
  be32(1);
  be32(2);
  bytes += static_cast<char>(1);
  be32(7);
  be16(1);
  be16(2);
  be16(static_cast<std::uint16_t>(-3));
  be32(500);
  be16(4);
  be16(5);
  be16(6);
  be32(1500);
  const auto r = ParsePly(bytes, "be.ply");
  ASSERT_EQ(r.scan.points.size(), 2u);
  EXPECT_EQ(r.scan.points[0].position, Eigen::Vector3f(1, 2, -3));
  EXPECT_EQ(r.scan.stamp_ns, 500);  // integer time: ns
  EXPECT_EQ(r.scan.points[1].time_offset_ns, 1000);
  // The same file cut inside the face list.
  const std::size_t body = bytes.find("end_header\n") + 11;
  const auto e = Catch([&] { ParsePly(bytes.substr(0, body + 6), "cut.ply"); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().byte_offset, static_cast<std::int64_t>(body));
}

TEST(PlyIo, HeaderWithoutEndHeader) {
  const std::string dir = test::MakeTempDir("ply_bad");
  const std::string path = dir + "/noend.ply";
  WriteBytes(path, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
  const auto e = Catch([&] { ReadPly(path); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, path);
  EXPECT_EQ(e.location().line, 4);
  EXPECT_NE(e.message().find("end_header"), std::string::npos);
}

TEST(PlyIo, ElementCountLargerThanTheFile) {
  const std::string dir = test::MakeTempDir("ply_bad");
  const std::string path = dir + "/count.ply";
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  WriteBytes(path, header + std::string(12 * 10, '\0'));
  const auto e = Catch([&] { ReadPly(path); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, path);
  ASSERT_TRUE(e.location().byte_offset.has_value());
  EXPECT_NE(e.message().find("1000 items"), std::string::npos);

  const std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n1 2 3\n4 5 6\n";
  const auto a = Catch([&] { ParsePly(ascii, "count_ascii.ply"); });
  EXPECT_EQ(a.location().line, 9);
  EXPECT_NE(a.message().find("2 of the 3"), std::string::npos);
}

TEST(PlyIo, DataBeyondTheDeclaredCountIsReadAsDeclaredAndReported) {
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  auto logger = std::make_shared<core::MemoryLogger>();
  PointCloudReadOptions options;
  options.logger = logger;
  const auto r = ParsePly(header + std::string(12 * 3, '\0'), "more.ply", options);
  EXPECT_EQ(r.scan.points.size(), 2u);
  EXPECT_TRUE(logger->Contains("more.ply: 12 bytes after the last item", core::LogLevel::kWarning));

  const std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n1 2 3\n4 5 6\n";
  auto ascii_log = std::make_shared<core::MemoryLogger>();
  options.logger = ascii_log;
  EXPECT_EQ(ParsePly(ascii, "more_ascii.ply", options).scan.points.size(), 1u);
  EXPECT_TRUE(
      ascii_log->Contains("more_ascii.ply:9: data after the last item", core::LogLevel::kWarning));
}

TEST(PlyIo, MalformedHeaders) {
  EXPECT_EQ(Catch([] { ParsePly("plx\n", "a.ply"); }).location().line, 1);
  EXPECT_EQ(Catch([] {
              ParsePly("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n",
                       "b.ply");
            })
                .location()
                .line,
            4);
  EXPECT_EQ(Catch([] {
              ParsePly(
                  "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                  "end_header\n1\n",
                  "c.ply");
            })
                    .message()
                    .find("x, y and z") != std::string::npos,
            true);
  EXPECT_EQ(Catch([] {
              ParsePly(
                  "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                  "property float y\nproperty float z\nend_header\n1 two 3\n",
                  "d.ply");
            })
                .location()
                .line,
            8);
}

}  // namespace
}  // namespace fieldslam::io
