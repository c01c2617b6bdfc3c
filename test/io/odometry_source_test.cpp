// Tests io/odometry_source.hpp through the dataset façade: another system's trajectory plus a
// GNSS log as one time-ordered stream, the files resolved from the dataset folder, and the
// errors and warnings of a wrong layout.
#include "io/odometry_source.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <variant>

#include "core/error.hpp"
#include "io/dataset.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

using test::Catch;
namespace fs = std::filesystem;

void Write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// Three TUM poses 1 s apart and four fixes of a position log on a clock starting at 100 s.
std::string MakeFolder(const std::string& name) {
  const std::string dir = test::MakeTempDir(name);
  Write(fs::path(dir) / "odometry" / "est.tum",
        "# t x y z qx qy qz qw\n"
        "10.0 0 0 0 0 0 0 1\n"
        "11.0 1 0 0 0 0 0 1\n"
        "12.0 2 0 0 0 0 0.7071068 0.7071068\n");
  Write(fs::path(dir) / "fixes.csv",
        "time,x,y,z\n100.0,5,5,0\n100.5,5.5,5,0\n101.0,6,5,0\n102.0,7,5,0\n");
  return dir;
}

DatasetOptions OdometryOptions(const std::string& trajectory) {
  DatasetOptions o;
  o.format = "odometry";
  o.odometry.trajectory = trajectory;
  return o;
}

std::vector<core::Measurement> Drain(MeasurementSource& source) {
  std::vector<core::Measurement> all;
  while (auto m = source.Next()) all.push_back(*m);
  return all;
}

TEST(OdometrySource, PosesAndFixesComeInTimeOrderWithTheClockRebasedToTheFirstPose) {
  const std::string dir = MakeFolder("odometry_source_order");
  DatasetOptions o = OdometryOptions("odometry/est.tum");
  o.odometry.gnss_clock = "first_pose";
  const DatasetInfo info = InspectDataset(dir, o);
  EXPECT_EQ(info.format, "odometry");
  EXPECT_TRUE(info.has_odometry);
  EXPECT_TRUE(info.has_gnss);  // the folder's only position log, found
  EXPECT_EQ(info.counts.at("odometry"), 3u);
  EXPECT_EQ(info.counts.at("gnss"), 4u);

  auto source = OpenDataset(dir, o);
  const auto all = Drain(*source);
  ASSERT_EQ(all.size(), 7u);
  core::Timestamp last = 0;
  std::size_t poses = 0, fixes = 0;
  for (const auto& m : all) {
    EXPECT_GE(core::StampOf(m), last);
    last = core::StampOf(m);
    if (const auto* p = std::get_if<core::OdometryPose>(&m)) {
      EXPECT_EQ(p->index, static_cast<std::int64_t>(poses));
      EXPECT_DOUBLE_EQ(p->t_odom_body.x(), static_cast<double>(poses));
      ++poses;
    } else if (const auto* f = std::get_if<core::GnssFix>(&m)) {
      EXPECT_TRUE(f->local);
      ++fixes;
    }
  }
  EXPECT_EQ(poses, 3u);
  EXPECT_EQ(fixes, 4u);
  // first_pose: the first fix (100 s) lands on the first pose (10 s), the rest keep their steps.
  EXPECT_EQ(core::StampOf(all.front()), 10'000'000'000);
  EXPECT_EQ(core::StampOf(all.back()), 12'000'000'000);
  // At equal stamps the poses come first (the stream order breaks ties).
  const auto* last_fix = std::get_if<core::GnssFix>(&all.back());
  ASSERT_NE(last_fix, nullptr);
  EXPECT_EQ(last_fix->stamp_ns, 12'000'000'000);

  // `same`: the log's clock as written, so every fix comes after the poses.
  o.odometry.gnss_clock = "same";
  auto same = OpenDataset(dir, o);
  const auto later = Drain(*same);
  EXPECT_TRUE(std::holds_alternative<core::GnssFix>(later.back()));
  EXPECT_EQ(core::StampOf(later.back()), 102'000'000'000);
}

TEST(OdometrySource, KittiPosesTakeTheirStampsFromTheTimesFile) {
  const std::string dir = test::MakeTempDir("odometry_source_kitti");
  Write(fs::path(dir) / "poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.5 0 1 0 0 0 0 1 0\n");
  Write(fs::path(dir) / "times.txt", "0.0\n0.1\n");
  DatasetOptions o = OdometryOptions("poses.txt");
  const auto missing = Catch([&] { InspectDataset(dir, o); });
  EXPECT_EQ(missing.kind(), core::ErrorKind::kConfig);
  EXPECT_EQ(missing.location().key, "dataset.odometry.times");
  o.odometry.times = "times.txt";
  const DatasetInfo info = InspectDataset(dir, o);
  EXPECT_FALSE(info.has_gnss);
  auto source = OpenDataset(dir, o);
  const auto all = Drain(*source);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(core::StampOf(all[1]), 100'000'000);
}

TEST(OdometrySource, ABadLayoutIsAnErrorNamingTheKeyOrTheFile) {
  const std::string dir = MakeFolder("odometry_source_errors");
  // No trajectory named: the folder is not a dataset of any kind.
  DatasetOptions none;
  none.format = "odometry";
  const auto unnamed = Catch([&] { OpenDataset(dir, none); });
  EXPECT_EQ(unnamed.kind(), core::ErrorKind::kConfig);
  EXPECT_EQ(unnamed.location().key, "dataset.odometry.trajectory");
  // A trajectory that is not there.
  const auto absent = Catch([&] { OpenDataset(dir, OdometryOptions("nope.tum")); });
  EXPECT_EQ(absent.kind(), core::ErrorKind::kConfig);
  EXPECT_NE(std::string(absent.what()).find("nope.tum"), std::string::npos);
  // Two position logs: which one is meant must be said.
  Write(fs::path(dir) / "other.txt", "t x y z\n1 2 3 4\n");
  const auto two = Catch([&] { InspectDataset(dir, OdometryOptions("odometry/est.tum")); });
  EXPECT_EQ(two.kind(), core::ErrorKind::kInput);
  DatasetOptions named = OdometryOptions("odometry/est.tum");
  named.odometry.gnss = "other.txt";
  EXPECT_EQ(InspectDataset(dir, named).counts.at("gnss"), 1u);
  // A GNSS file of no known layout names the file.
  Write(fs::path(dir) / "junk.txt", "hello world\n");
  named.odometry.gnss = "junk.txt";
  const auto junk = Catch([&] { InspectDataset(dir, named); });
  EXPECT_EQ(junk.kind(), core::ErrorKind::kInput);
  EXPECT_NE(junk.location().file.find("junk.txt"), std::string::npos);
  // A ground truth named relative to the dataset folder is found there.
  named.odometry.gnss = "other.txt";
  named.ground_truth = "odometry/est.tum";
  EXPECT_EQ(InspectDataset(dir, named).ground_truth_path,
            (fs::path(dir) / "odometry/est.tum").lexically_normal().string());
}

TEST(OdometrySource, TheSimulatorsAslGnssCsvIsReadBesideTheTrajectory) {
  const std::string dir = test::MakeTempDir("odometry_source_asl");
  Write(fs::path(dir) / "est.tum", "0.5 0 0 0 0 0 0 1\n1.5 1 0 0 0 0 0 1\n");
  Write(fs::path(dir) / "mav0" / "gnss0" / "data.csv",
        "#timestamp [ns],latitude [deg],longitude [deg],altitude [m],horizontal_accuracy [m],"
        "vertical_accuracy [m]\n"
        "1000000000,45.0,9.0,100.0,0.5,1.0\n");
  const DatasetOptions o = OdometryOptions("est.tum");
  auto source = OpenDataset(dir, o);
  const auto all = Drain(*source);
  ASSERT_EQ(all.size(), 3u);
  const auto* fix = std::get_if<core::GnssFix>(&all[1]);
  ASSERT_NE(fix, nullptr);
  EXPECT_FALSE(fix->local);
  EXPECT_DOUBLE_EQ(fix->latitude_deg, 45.0);
}

}  // namespace
}  // namespace fieldslam::io
