// Tests io/point_map_io.hpp: map points round-trip through PCD and PLY; bad extensions.
#include "io/point_map_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.hpp"
#include "io/point_cloud_io.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

using test::Catch;

TEST(PointMapIo, RoundTripsThroughPcdAndPly) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 1000; ++i) {
    // Float-representable coordinates (the LiDAR map stores floats): exact round trip.
    points.emplace_back(static_cast<float>(0.37 * i - 150.0), static_cast<float>(std::sin(i)),
                        static_cast<float>(-2.5 + 0.001 * i));
  }
  const std::string dir = test::MakeTempDir("point_map_io");
  for (const char* name : {"map.pcd", "map.ply", "nested/folder/map.PLY"}) {
    const std::string path = dir + "/" + name;
    WritePointMap(path, points);
    const PointCloudReadResult back = ReadPointCloud(path);
    ASSERT_EQ(back.scan.points.size(), points.size()) << name;
    for (std::size_t i = 0; i < points.size(); ++i) {
      EXPECT_EQ(back.scan.points[i].position.cast<double>(), points[i]) << name << " " << i;
    }
    EXPECT_FALSE(back.scan.has_point_time);
    // Written atomically: no temporary file is left beside it.
    for (const auto& entry :
         std::filesystem::directory_iterator(std::filesystem::path(path).parent_path())) {
      EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
    }
  }
  WritePointMap(dir + "/empty.pcd", {});
  EXPECT_TRUE(ReadPointCloud(dir + "/empty.pcd").scan.points.empty());
}

TEST(PointMapIo, RejectsOtherExtensions) {
  const std::string dir = test::MakeTempDir("point_map_io_bad");
  for (const char* name : {"map.bin", "map.xyz", "map"}) {
    const auto e = Catch([&] { WritePointMap(dir + "/" + name, {Eigen::Vector3d::Zero()}); });
    EXPECT_EQ(e.kind(), core::ErrorKind::kInvalidArgument) << name;
    EXPECT_FALSE(std::filesystem::exists(dir + "/" + name));
  }
}

}  // namespace
}  // namespace fieldslam::io
