// Tests io/scan_folder_source.hpp: natural order, times.txt and rate stamps, bad folders, lazy
// reading, and the dataset façade's detection (synthetic folders in a temp dir, shared scans).
#include "io/scan_folder_source.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.hpp"
#include "io/dataset.hpp"
#include "io/point_cloud_io.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

using test::Catch;
using test::WriteBytes;
namespace fs = std::filesystem;

// A scan of `n` points whose x is `tag` (to recognise it after reading).
core::LidarScan TaggedScan(float tag, int n = 3) {
  core::LidarScan scan;
  for (int i = 0; i < n; ++i) {
    core::LidarPoint p;
    p.position = Eigen::Vector3f(tag, static_cast<float>(i), 1.0f);
    scan.points.push_back(p);
  }
  return scan;
}

std::vector<std::shared_ptr<const core::LidarScan>> Drain(MeasurementSource& source) {
  std::vector<std::shared_ptr<const core::LidarScan>> out;
  while (auto m = source.Next()) {
    out.push_back(std::get<std::shared_ptr<const core::LidarScan>>(*m));
  }
  return out;
}

// A folder with scans named by `names` (tag = position in `names`).
std::string MakeFolder(const std::string& test_name, const std::vector<std::string>& names) {
  const std::string dir = test::MakeTempDir(test_name);
  for (std::size_t k = 0; k < names.size(); ++k) {
    WritePointCloud(dir + "/" + names[k], TaggedScan(static_cast<float>(k)));
  }
  return dir;
}

TEST(ScanFolder, NaturalOrderComparesDigitRunsAsNumbers) {
  EXPECT_TRUE(NaturalLess("2.pcd", "10.pcd"));
  EXPECT_FALSE(NaturalLess("10.pcd", "2.pcd"));
  EXPECT_TRUE(NaturalLess("frame_9.pcd", "frame_10.pcd"));
  EXPECT_TRUE(NaturalLess("000009.bin", "000010.bin"));
  EXPECT_TRUE(NaturalLess("scan1a", "scan1b"));
  EXPECT_TRUE(NaturalLess("a.pcd", "b.pcd"));
  EXPECT_TRUE(NaturalLess("7.pcd", "007.pcd"));  // equal value: fewer leading zeros first
  EXPECT_FALSE(NaturalLess("007.pcd", "7.pcd"));
  EXPECT_TRUE(NaturalLess("0.pcd", "00.pcd"));
  EXPECT_TRUE(NaturalLess("scan", "scan1"));
  EXPECT_FALSE(NaturalLess("x.pcd", "x.pcd"));
  std::vector<std::string> names = {"10.pcd", "1.pcd", "frame", "2.pcd", "100.pcd", "9.pcd"};
  std::sort(names.begin(), names.end(), [](auto& a, auto& b) { return NaturalLess(a, b); });
  EXPECT_EQ(names,
            (std::vector<std::string>{"1.pcd", "2.pcd", "9.pcd", "10.pcd", "100.pcd", "frame"}));
}

TEST(ScanFolder, StampsFromTimesTxtInNaturalOrder) {
  const std::string dir = MakeFolder("scans_times", {"1.pcd", "2.pcd", "10.pcd"});
  WriteBytes(dir + "/times.txt",
             "# seconds\n1403715273.262142\n\n1403715273.362142\n1403715273.5\n");
  WriteBytes(dir + "/SOURCE.md", "not a scan\n");
  fs::create_directories(dir + "/upstream");
  WriteBytes(dir + "/upstream/0.pcd", "ignored: sub-folders are not read");
  auto source = OpenScanFolder(dir);
  EXPECT_EQ(source->SizeHint(), 3u);
  const auto scans = Drain(*source);
  ASSERT_EQ(scans.size(), 3u);
  const core::Timestamp expected[] = {1403715273262142000LL, 1403715273362142000LL,
                                      1403715273500000000LL};
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(scans[k]->stamp_ns, expected[k]);
    EXPECT_EQ(scans[k]->points.size(), 3u);
    EXPECT_EQ(scans[k]->points[0].position.x(), static_cast<float>(k));  // 1, 2, 10
  }
  EXPECT_EQ(fs::path(scans[2]->source).filename(), "10.pcd");

  // The same folder through the dataset façade.
  EXPECT_EQ(DetectDatasetFormat(dir), "scans");
  const DatasetInfo info = InspectDataset(dir);
  EXPECT_EQ(info.format, "scans");
  EXPECT_TRUE(info.has_lidar);
  EXPECT_FALSE(info.has_imu);
  EXPECT_TRUE(info.has_times);
  EXPECT_EQ(info.counts.at("lidar"), 3u);
  EXPECT_EQ(info.calibration.body_frame, "lidar");
  DatasetOptions window;
  window.start_s = 0.15;
  const auto windowed = Drain(*OpenDataset(dir, window));
  ASSERT_EQ(windowed.size(), 1u);
  EXPECT_EQ(windowed[0]->stamp_ns, expected[2]);
}

TEST(ScanFolder, StampsFromTheScanRateWithoutTimesTxt) {
  const std::string dir = MakeFolder("scans_rate", {"s_0.bin", "s_1.bin", "s_2.bin"});
  auto logger = std::make_shared<core::MemoryLogger>();
  DatasetOptions options;
  options.scans.scan_rate_hz = 20.0;
  EXPECT_FALSE(InspectDataset(dir, options).has_times);
  const auto scans = Drain(*OpenDataset(dir, options, logger));
  ASSERT_EQ(scans.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(scans[k]->stamp_ns, static_cast<core::Timestamp>(k) * 50'000'000);
    EXPECT_EQ(scans[k]->points[0].position.x(), static_cast<float>(k));
  }
  EXPECT_TRUE(logger->Contains("no times.txt", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains("20 Hz", core::LogLevel::kWarning));
  options.lidar = false;  // a scan folder has nothing else: an empty stream and a warning
  EXPECT_TRUE(Drain(*OpenDataset(dir, options, logger)).empty());
  EXPECT_TRUE(logger->Contains("dataset.lidar is false", core::LogLevel::kWarning));
}

TEST(ScanFolder, TimesTxtOfTheWrongLengthOrWithBadLinesIsAnError) {
  const std::string dir = MakeFolder("scans_bad_times", {"a1.ply", "a2.ply", "a3.ply"});
  const std::string times = dir + "/times.txt";
  WriteBytes(times, "0.0\n0.1\n");
  auto e = Catch([&] { OpenScanFolder(dir); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, times);
  EXPECT_EQ(e.location().line, 2);
  EXPECT_NE(e.message().find("2 stamps for 3 .ply scans"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("a3.ply"), std::string::npos) << e.what();
  EXPECT_EQ(Catch([&] { InspectDataset(dir); }).location().file, times);

  WriteBytes(times, "0.0\n0.1\n0.2\n\n0.3\n");
  e = Catch([&] { OpenScanFolder(dir); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().line, 5);
  EXPECT_NE(e.message().find("more stamps than scans"), std::string::npos) << e.what();

  WriteBytes(times, "0.0\n0.1 s\n0.2\n");
  e = Catch([&] { OpenScanFolder(dir); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().line, 2);
  EXPECT_NE(e.message().find("'0.1 s'"), std::string::npos) << e.what();

  // Duplicated and non-finite stamps skip their scan with a warning; the rest is read.
  WriteBytes(times, "0.0\n0.0\nnan\n");
  auto logger = std::make_shared<core::MemoryLogger>();
  const auto scans = Drain(*OpenScanFolder(dir, {}, logger));
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_TRUE(logger->Contains(times + ":2: duplicated", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains(times + ":3: time is not finite", core::LogLevel::kWarning));
}

TEST(ScanFolder, EmptyMissingAndMixedFolders) {
  const std::string empty = test::MakeTempDir("scans_empty");
  WriteBytes(empty + "/times.txt", "0.0\n");
  EXPECT_FALSE(LooksLikeScanFolder(empty));
  auto e = Catch([&] { FindScanFolderLayout(empty); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, empty);
  DatasetOptions forced;
  forced.format = "scans";
  EXPECT_EQ(Catch([&] { OpenDataset(empty, forced); }).kind(), core::ErrorKind::kInput);
  EXPECT_EQ(Catch([&] { OpenDataset(empty); }).kind(), core::ErrorKind::kInput);
  EXPECT_EQ(Catch([] { FindScanFolderLayout("/nonexistent/scans"); }).kind(),
            core::ErrorKind::kNotFound);

  const std::string mixed = MakeFolder("scans_mixed", {"0.bin", "1.bin", "map.pcd"});
  e = Catch([&] { OpenDataset(mixed); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().file, mixed);
  EXPECT_NE(e.message().find("2 .bin, 1 .pcd"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("dataset.scans.extension"), std::string::npos) << e.what();
  DatasetOptions bin;
  bin.scans.extension = "bin";
  EXPECT_EQ(Drain(*OpenDataset(mixed, bin)).size(), 2u);
  bin.scans.extension = "ply";
  EXPECT_EQ(Catch([&] { OpenDataset(mixed, bin); }).kind(), core::ErrorKind::kInput);
  EXPECT_EQ(Catch([&] { FindScanFolderLayout(mixed, "las"); }).kind(),
            core::ErrorKind::kInvalidArgument);
  EXPECT_EQ(Catch([] {
              core::LoadConfigDefaults<DatasetOptions>({{"scans.extension", "las"}});
            }).kind(),
            core::ErrorKind::kConfig);
  EXPECT_EQ(
      core::LoadConfigDefaults<DatasetOptions>({{"format", "scans"}, {"scans.scan_rate_hz", "5"}})
          .scans.scan_rate_hz,
      5.0);
}

TEST(ScanFolder, UnreadableScansAreSkippedAndScansAreReadOnlyWhenPulled) {
  const std::string dir = MakeFolder("scans_corrupt", {"0.bin", "1.bin", "2.bin", "3.bin"});
  WriteBytes(dir + "/1.bin", std::string(18, '\0'));  // truncated: not a multiple of 16 bytes
  auto logger = std::make_shared<core::MemoryLogger>();
  auto source = OpenScanFolder(dir, {}, logger);
  ASSERT_TRUE(source->Next());
  fs::remove(dir + "/3.bin");  // listed at open, gone when pulled: the reader is lazy
  const auto rest = Drain(*source);
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_EQ(rest[0]->points[0].position.x(), 2.0f);
  EXPECT_TRUE(logger->Contains(dir + "/1.bin", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains("truncated", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains(dir + "/3.bin", core::LogLevel::kWarning));
}

TEST(ScanFolder, PerPointTimesStayRelativeToTheScan) {
  const std::string dir = test::MakeTempDir("scans_point_time");
  core::LidarScan relative = TaggedScan(0.0f);  // sweep-relative file times 10..30 ms
  relative.has_point_time = true;
  for (std::size_t i = 0; i < 3; ++i) {
    relative.points[i].time_offset_ns = static_cast<std::int32_t>(10'000'000 * (i + 1));
  }
  WritePointCloud(dir + "/0.ply", relative);
  core::LidarScan absolute = relative;  // absolute file times 991.61 .. 991.63 s
  absolute.stamp_ns = 991'600'000'000LL;
  WritePointCloud(dir + "/1.ply", absolute);
  WriteBytes(dir + "/times.txt", "5.0\n5.1\n");
  const auto scans = Drain(*OpenScanFolder(dir));
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0]->stamp_ns, 5'000'000'000LL);
  EXPECT_EQ(scans[1]->stamp_ns, 5'100'000'000LL);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(scans[0]->has_point_time);
    // (t is written as double seconds: allow the ns rounding of the round trip)
    EXPECT_NEAR(scans[0]->points[i].time_offset_ns, 10'000'000 * static_cast<int>(i + 1), 2);
    EXPECT_NEAR(scans[1]->points[i].time_offset_ns, 10'000'000 * static_cast<int>(i), 2);
  }
}

TEST(ScanFolder, SharedScanFoldersAreDetected) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti_scans/000005.bin");
  FIELDSLAM_REQUIRE_SHARED_DATA("ouster_moving/frame_000002.pcd");
  const DatasetInfo kitti = InspectDataset(test::SharedDataPath("kitti_scans"));
  EXPECT_EQ(kitti.format, "scans");
  EXPECT_EQ(kitti.counts.at("lidar"), 6u);
  const auto kitti_scans = Drain(*OpenDataset(test::SharedDataPath("kitti_scans")));
  ASSERT_EQ(kitti_scans.size(), 6u);
  EXPECT_EQ(fs::path(kitti_scans[5]->source).filename(), "000005.bin");
  EXPECT_GT(kitti_scans[0]->points.size(), 100'000u);
  EXPECT_EQ(kitti_scans[1]->stamp_ns, 100'000'000);

  const DatasetInfo ouster = InspectDataset(test::SharedDataPath("ouster_moving"));
  EXPECT_EQ(ouster.format, "scans");  // imu.csv, SOURCE.md and upstream/ are ignored
  EXPECT_EQ(ouster.counts.at("lidar"), 3u);
  const auto ouster_scans = Drain(*OpenDataset(test::SharedDataPath("ouster_moving")));
  ASSERT_EQ(ouster_scans.size(), 3u);
  for (const auto& scan : ouster_scans) {
    EXPECT_TRUE(scan->has_point_time);
    EXPECT_TRUE(scan->has_ring);
    std::int32_t latest = 0;
    for (const auto& p : scan->points) latest = std::max(latest, p.time_offset_ns);
    EXPECT_GT(latest, 90'000'000);  // a 10 Hz sweep spans ~100 ms
    EXPECT_LT(latest, 110'000'000);
  }
}

}  // namespace
}  // namespace fieldslam::io
