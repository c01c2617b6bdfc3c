// Tests io/xyz_text_io.hpp: headers, separators, comments, the libpointmatcher clouds, bad rows.
#include "io/xyz_text_io.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "io/line_reader.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

using test::Catch;
using test::WriteBytes;

TEST(XyzTextIo, HeaderNamesTheColumns) {
  const std::string path = test::MakeTempDir("xyz_header") + "/cloud.csv";
  WriteBytes(path,
             "# exported\nnx, z ,y,x,intensity,ring,t\n"
             "0,3,2,1,0.5,7,0.25\r\n\n0;6;5;4;0.75;8;0.5\n0 nan 1 1 0 0 0\n");
  auto logger = std::make_shared<core::MemoryLogger>();
  PointCloudReadOptions options;
  options.logger = logger;
  const PointCloudReadResult r = ReadXyzText(path, options);
  ASSERT_EQ(r.scan.points.size(), 2u);
  EXPECT_EQ(r.points_in_file, 3u);
  EXPECT_EQ(r.dropped_non_finite, 1u);
  EXPECT_EQ(r.scan.points[1].position, Eigen::Vector3f(4, 5, 6));
  EXPECT_FLOAT_EQ(r.scan.points[1].intensity, 0.75f);
  EXPECT_TRUE(r.scan.has_ring);
  EXPECT_EQ(r.scan.points[0].ring, 7);
  EXPECT_TRUE(r.scan.has_point_time);
  EXPECT_EQ(r.scan.stamp_ns, 250'000'000);
  EXPECT_EQ(r.scan.points[1].time_offset_ns, 250'000'000);
  EXPECT_EQ(r.fields.size(), 7u);
  EXPECT_TRUE(logger->Contains("dropped", core::LogLevel::kWarning));
}

TEST(XyzTextIo, WithoutHeaderTheFirstThreeColumnsArePositions) {
  const std::string path = test::MakeTempDir("xyz_plain") + "/cloud.xyz";
  WriteBytes(path, "1 2 3 255 0 0\n  4.5e+00\t5 6\n// comment\n");
  const PointCloudReadResult r = ReadXyzText(path);
  ASSERT_EQ(r.scan.points.size(), 2u);
  EXPECT_EQ(r.scan.points[0].position, Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(r.scan.points[1].position, Eigen::Vector3f(4.5f, 5, 6));
  EXPECT_FALSE(r.scan.has_point_time);
  EXPECT_FALSE(r.scan.has_ring);
}

TEST(XyzTextIo, BadRowsNameFileAndLine) {
  const std::string dir = test::MakeTempDir("xyz_bad");
  WriteBytes(dir + "/short.csv", "x,y,z\n1,2,3\n1,2\n");
  auto e = Catch([&] { ReadXyzText(dir + "/short.csv"); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, dir + "/short.csv");
  EXPECT_EQ(e.location().line, 3);
  WriteBytes(dir + "/word.csv", "1,2,3\n1,two,3\n");
  e = Catch([&] { ReadXyzText(dir + "/word.csv"); });
  EXPECT_EQ(e.location().line, 2);
  EXPECT_NE(e.message().find("'two'"), std::string::npos) << e.what();
  WriteBytes(dir + "/noxyz.csv", "a,b,c\n1,2,3\n");
  EXPECT_EQ(Catch([&] { ReadXyzText(dir + "/noxyz.csv"); }).location().line, 1);
  EXPECT_EQ(Catch([&] { ReadXyzText(dir + "/missing.csv"); }).kind(), core::ErrorKind::kNotFound);
}

TEST(XyzTextIo, LibpointmatcherCarClouds) {
  FIELDSLAM_REQUIRE_SHARED_DATA("registration_pairs/libpointmatcher/car_cloud400.csv");
  const std::string dir = test::SharedDataPath("registration_pairs/libpointmatcher/");
  const PointCloudReadResult with_header = ReadXyzText(dir + "car_cloud400.csv");
  EXPECT_EQ(with_header.points_in_file, CountDataLines(dir + "car_cloud400.csv") - 1);
  EXPECT_GT(with_header.scan.points.size(), 10'000u);
  EXPECT_NEAR(with_header.scan.points[0].position.x(), -3.5376f, 1e-5f);
  const PointCloudReadResult plain = ReadXyzText(dir + "car_cloud401.csv");  // no header
  EXPECT_NEAR(plain.scan.points[0].position.x(), 2.6247663f, 1e-6f);
  EXPECT_EQ(plain.points_in_file, CountDataLines(dir + "car_cloud401.csv"));
}

}  // namespace
}  // namespace fieldslam::io
