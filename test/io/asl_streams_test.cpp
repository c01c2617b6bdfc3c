#include "io/asl_streams.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <variant>

#include "core/error.hpp"
#include "core/logger.hpp"
#include "io/point_cloud_io.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

using test::Catch;
using test::WriteBytes;

core::LidarScan TwoPoints() {
  core::LidarScan s;
  s.has_point_time = true;
  s.has_ring = true;
  for (int i = 0; i < 2; ++i) {
    core::LidarPoint p;
    p.position = Eigen::Vector3f(1.0f + static_cast<float>(i), 2.0f, 3.0f);
    p.time_offset_ns = 50'000'000 * i;
    p.ring = static_cast<std::uint16_t>(i);
    s.points.push_back(p);
  }
  return s;
}

TEST(AslLidar, ScansCarryTheRowStampAndMissingFilesAreSkipped) {
  const std::string dir = test::MakeTempDir("asl_lidar");
  std::filesystem::create_directories(dir + "/data");
  WritePointCloud(dir + "/data/100.pcd", TwoPoints());
  WritePointCloud(dir + "/data/300.pcd", TwoPoints());
  WriteBytes(dir + "/data.csv",
             "#timestamp [ns],filename\n100,100.pcd\n200,missing.pcd\n300,300.pcd\n300,300.pcd\n");
  auto log = std::make_shared<core::MemoryLogger>();
  auto stream = OpenAslLidarStream(dir + "/data.csv", dir + "/data", log);
  std::vector<core::Timestamp> stamps;
  while (stream->PeekStamp()) {
    auto m = stream->Take();
    if (!m) continue;
    const auto& scan = std::get<std::shared_ptr<const core::LidarScan>>(*m);
    EXPECT_EQ(scan->points.size(), 2u);
    EXPECT_EQ(scan->points[1].time_offset_ns, 50'000'000);
    stamps.push_back(scan->stamp_ns);
  }
  EXPECT_EQ(stamps, (std::vector<core::Timestamp>{100, 300}));
  EXPECT_TRUE(log->Contains("missing.pcd", core::LogLevel::kWarning));
  EXPECT_TRUE(log->Contains("data.csv:5: duplicated stamp", core::LogLevel::kWarning));
}

TEST(AslGnss, FixesAndBadRows) {
  const std::string dir = test::MakeTempDir("asl_gnss");
  WriteBytes(dir + "/data.csv",
             "#timestamp [ns],lat,lon,alt,hacc,vacc,nsat\n"
             "1000,38.5,-7.9,183.3,0.29,0.58,15\n"
             "2000,nan,-7.9,183.3,0.29,0.58,15\n"
             "3000,38.5,-7.9,183.3,-1,0.58,15\n"
             "4000,38.6,-7.8,180.0,1.5,3.0\n");
  auto log = std::make_shared<core::MemoryLogger>();
  auto stream = OpenAslGnssStream(dir + "/data.csv", log);
  std::vector<core::GnssFix> fixes;
  while (stream->PeekStamp()) {
    if (auto m = stream->Take()) fixes.push_back(std::get<core::GnssFix>(*m));
  }
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_DOUBLE_EQ(fixes[0].latitude_deg, 38.5);
  EXPECT_DOUBLE_EQ(fixes[0].horizontal_accuracy_m, 0.29);
  EXPECT_EQ(fixes[0].num_satellites, 15);
  EXPECT_EQ(fixes[1].stamp_ns, 4000);
  EXPECT_EQ(fixes[1].num_satellites, 0);
  EXPECT_TRUE(log->Contains("data.csv:3:", core::LogLevel::kWarning));
  EXPECT_TRUE(log->Contains("data.csv:4:", core::LogLevel::kWarning));

  // An impossible satellite count (found by fuzz/: a cast to int that overflowed) skips the fix.
  WriteBytes(dir + "/nsat.csv",
             "5000,38.6,-7.8,180.0,1.5,3.0,9100000000\n6000,38.6,-7.8,180.0,1.5,3.0,nan\n"
             "7000,38.6,-7.8,180.0,1.5,3.0,8\n");
  auto nsat_log = std::make_shared<core::MemoryLogger>();
  auto nsat = OpenAslGnssStream(dir + "/nsat.csv", nsat_log);
  std::vector<core::GnssFix> kept;
  while (nsat->PeekStamp()) {
    if (auto m = nsat->Take()) kept.push_back(std::get<core::GnssFix>(*m));
  }
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].num_satellites, 8);
  EXPECT_TRUE(nsat_log->Contains("nsat.csv:1: GNSS fix with an impossible satellite count",
                                 core::LogLevel::kWarning));
  EXPECT_TRUE(nsat_log->Contains("nsat.csv:2:", core::LogLevel::kWarning));

  WriteBytes(dir + "/short.csv", "1000,38.5,-7.9\n");
  const core::Error e = Catch([&] {
    auto s = OpenAslGnssStream(dir + "/short.csv", log);
    s->PeekStamp();
  });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_NE(std::string(e.what()).find("short.csv:1"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace fieldslam::io
