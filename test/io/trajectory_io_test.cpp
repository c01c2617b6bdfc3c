// Trajectory files: parsing, the bad-input policy (clear file:line errors), quaternion
// normalization, exact stamps, round trips through the atomic writers.
#include "io/trajectory_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

std::string Write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

using test::Catch;

TEST(TrajectoryIo, ReadsTumWithCommentsAndExactStamps) {
  const auto t = ParseTum(
      "# stamp tx ty tz qx qy qz qw\n"
      "1305031102.160407 1 2 3 0 0 0 1\n"
      "\n"
      "1305031102.194330 1.5 2 3 0 0 0.7071067811865476 0.7071067811865476\r\n",
      "mem.tum");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.stamps_ns[0], 1305031102160407000LL);  // exact, not through double
  EXPECT_DOUBLE_EQ(t.stamps_s[1], 1305031102.194330);
  EXPECT_EQ(t.lines[1], 4);
  EXPECT_NEAR(t.poses[1](0, 1), -1.0, 1e-12);  // 90 deg about z
  EXPECT_DOUBLE_EQ(t.position(0).z(), 3.0);
  EXPECT_TRUE(t.accuracy_m.empty());
}

TEST(TrajectoryIo, WrongColumnCountNamesFileAndLine) {
  const auto e = Catch([] { ParseTum("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n", "bad.tum"); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_NE(std::string(e.what()).find("bad.tum:2"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("expected 8 columns"), std::string::npos) << e.what();
  const auto first = Catch([] { ParseTum("1 0 0 0 0 0 0\n", "short.tum"); });
  EXPECT_NE(std::string(first.what()).find("short.tum:1"), std::string::npos);
}

TEST(TrajectoryIo, NanAndGarbageAreRejected) {
  const auto nan = Catch([] { ParseTum("1 0 nan 0 0 0 0 1\n", "nan.tum"); });
  EXPECT_EQ(nan.kind(), core::ErrorKind::kInput);
  EXPECT_NE(std::string(nan.what()).find("'ty'"), std::string::npos) << nan.what();
  EXPECT_NE(std::string(nan.what()).find("non-finite"), std::string::npos);
  const auto junk = Catch([] { ParseTum("1 0 0 0 0 0 0 1x\n", "junk.tum"); });
  EXPECT_NE(std::string(junk.what()).find("cannot parse '1x'"), std::string::npos);
  EXPECT_THROW(ParseTum("1 0 0 0 0 0 0 0\n", "zero.tum"), core::Error);  // zero quaternion
}

TEST(TrajectoryIo, UnnormalizedQuaternionsAreNormalizedAndReported) {
  auto logger = std::make_shared<core::MemoryLogger>();
  const auto t = ParseTum("1 0 0 0 0 0 0 2\n2 0 0 0 0 0 1e-9 1.0000000001\n", "q.tum", logger);
  EXPECT_EQ(t.renormalized_quaternions, 1u);  // only the first is off by more than 1e-3
  EXPECT_TRUE(t.poses[0].leftCols<3>().isIdentity(1e-15));
  EXPECT_TRUE(logger->Contains("normalized", core::LogLevel::kWarning));
}

TEST(TrajectoryIo, DuplicatedAndSwappedStampsAreKeptAndReportedWithTheirLine) {
  auto logger = std::make_shared<core::MemoryLogger>();
  const auto t = ParseTum(
      "# t x y z qx qy qz qw\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n"
      "4 0 0 0 0 0 0 1\n3 0 0 0 0 0 0 1\n",
      "swapped.tum", logger);
  EXPECT_EQ(t.size(), 5u);  // kept, as evo keeps them
  EXPECT_TRUE(logger->Contains("swapped.tum:4: 1 duplicated and 1 backward stamp(s)",
                               core::LogLevel::kWarning));
  auto quiet = std::make_shared<core::MemoryLogger>();
  ParseTum("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n", "ok.tum", quiet);
  EXPECT_FALSE(quiet->Contains("stamp", core::LogLevel::kWarning));
}

TEST(TrajectoryIo, AccuracyColumnExtension) {
  const auto t = ParseTum("1 0 0 0 0 0 0 1 0.02\n2 1 0 0 0 0 0 1 12.5\n", "acc.tum");
  ASSERT_EQ(t.accuracy_m.size(), 2u);
  EXPECT_DOUBLE_EQ(t.accuracy_m[1], 12.5);
  EXPECT_THROW(ParseTum("1 0 0 0 0 0 0 1 -1\n", "neg.tum"), core::Error);
}

TEST(TrajectoryIo, KittiWithAndWithoutIndexAndTimes) {
  const std::string dir = test::MakeTempDir("traj_kitti");
  const auto p12 = Write(dir, "a.txt", "1 0 0 1 0 1 0 2 0 0 1 3\n1 0 0 4 0 1 0 5 0 0 1 6\n");
  const auto times = Write(dir, "t.txt", "0.0\n0.1\n");
  const auto a = ReadKitti(p12, times);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_DOUBLE_EQ(a.poses[1](1, 3), 5.0);
  EXPECT_EQ(a.stamps_ns[1], 100000000);
  const auto p13 = Write(dir, "b.txt", "7 1 0 0 1 0 1 0 2 0 0 1 3\n");
  EXPECT_EQ(ReadKitti(p13).frame_ids.at(0), 7);
  const auto short_times = Write(dir, "t1.txt", "0.0\n");
  EXPECT_THROW(ReadKitti(p12, short_times), core::Error);
  const auto bad = Write(dir, "c.txt", "1 0 0 1 0 1 0 2 0 0 1\n");
  const auto e = Catch([&] { ReadKitti(bad); });
  EXPECT_NE(std::string(e.what()).find("expected 12 columns"), std::string::npos) << e.what();
  EXPECT_EQ(Catch([&] { ReadKitti(dir + "/missing.txt"); }).kind(), core::ErrorKind::kNotFound);
}

// Found by fuzz/targets/trajectory_file.cpp: a frame index past int64 was cast to it (undefined
// behaviour, UBSan); it is an input error naming the line.
TEST(TrajectoryIo, KittiFrameIndexPastInt64IsAnInputError) {
  const std::string dir = test::MakeTempDir("traj_kitti_index");
  const auto path =
      Write(dir, "huge.txt", "0 1 0 0 1 0 1 0 2 0 0 1 3\n1.000000e+30 1 0 0 1 0 1 0 2 0 0 1 3\n");
  const core::Error e = Catch([&] { ReadKitti(path); });
  EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
  EXPECT_EQ(e.location().line, 2);
  EXPECT_NE(e.message().find("column 'frame'"), std::string::npos) << e.what();
}

TEST(TrajectoryIo, EurocCsv) {
  const std::string dir = test::MakeTempDir("traj_euroc");
  const auto path = Write(dir, "gt.csv",
                          "#timestamp, p_x, p_y, p_z, q_w, q_x, q_y, q_z\n"
                          "1403715524907143168,0.5,1.9,0.9,1,0,0,0\n"
                          "1403715524912143104,0.6,1.9,0.9,0,0,0,1\n");
  const auto t = ReadEuroc(path);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.stamps_ns[0], 1403715524907143168LL);
  EXPECT_DOUBLE_EQ(t.stamps_s[0], 1403715524907143168.0 / 1e9);  // evo: float(ns) / 1e9
  EXPECT_NEAR(t.poses[1](0, 0), -1.0, 1e-12);                    // 180 deg about z
  const auto bad = Write(dir, "bad.csv", "1,0,0,0,1,0,0\n");
  EXPECT_THROW(ReadEuroc(bad), core::Error);
}

TEST(TrajectoryIo, RoundTripsThroughWriters) {
  const std::string dir = test::MakeTempDir("traj_roundtrip");
  const auto t = ParseTum(
      "1700000000.123456789 1.25 -2.5 3.125 0.1 0.2 0.3 0.927361849549570 0.5\n"
      "1700000000.223456789 1.5 -2.5 3.0 0 0 0 1 2\n",
      "mem.tum");
  WriteTum(dir + "/out.tum", t);
  const auto back = ReadTum(dir + "/out.tum");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back.stamps_ns, t.stamps_ns);
  EXPECT_EQ(back.accuracy_m, t.accuracy_m);
  EXPECT_TRUE(back.poses[0].isApprox(t.poses[0], 1e-14));
  WriteKitti(dir + "/out.kitti", t);
  EXPECT_TRUE(ReadKitti(dir + "/out.kitti").poses[1].isApprox(t.poses[1], 1e-15));
  WriteEuroc(dir + "/out.csv", t);
  const auto e = ReadEuroc(dir + "/out.csv");
  EXPECT_EQ(e.stamps_ns, t.stamps_ns);
  EXPECT_TRUE(e.poses[0].isApprox(t.poses[0], 1e-14));
  // No temporary files are left behind.
  std::size_t files = 0;
  for (const auto& f : std::filesystem::directory_iterator(dir)) files += f.is_regular_file();
  EXPECT_EQ(files, 3u);
  const auto traj = t.ToTrajectory();
  EXPECT_EQ(traj[1].stamp_ns, t.stamps_ns[1]);
  EXPECT_TRUE(FromTrajectory(traj, "x").poses[0].isApprox(t.poses[0], 1e-12));
}

TEST(TrajectoryIo, ReadsEvoTestData) {
  FIELDSLAM_REQUIRE_SHARED_DATA("evo_test/freiburg1_xyz-rgbdslam.txt");
  EXPECT_EQ(ReadTum(test::SharedDataPath("evo_test/freiburg1_xyz-rgbdslam.txt")).size(), 788u);
  EXPECT_EQ(ReadEuroc(test::SharedDataPath("evo_test/V102_groundtruth.csv")).size(), 16702u);
  EXPECT_EQ(ReadKitti(test::SharedDataPath("evo_test/KITTI_00_gt.txt"),
                      test::SharedDataPath("evo_test/KITTI_00_gt_times.txt"))
                .stamps_s.size(),
            4541u);
  EXPECT_EQ(ReadTum(test::SharedDataPath("evo_test/georeferenced.tum")).size(), 1000u);
}

}  // namespace
}  // namespace fieldslam::io
