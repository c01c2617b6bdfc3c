// sim.faults: outages, the IMU clock jump and GNSS multipath as the written files show them;
// the list of faults through the config machinery (YAML, --set, the resolved config).
#include "sim/faults.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/geodesy.hpp"
#include "sim/dataset.hpp"
#include "test/support/data.hpp"

namespace fieldslam::sim {
namespace {

constexpr long long kT0 = 1'700'000'000'000'000'000LL;

/// A 12 s canal flight with every sensor but sonar, small images and sparse scans.
SimOptions Small() {
  SimOptions o;
  o.duration_s = 12.0;
  o.canal.length_m = 80.0;
  o.lidar.azimuth_step_deg = 2.0;
  o.lidar.rate_hz = 5.0;
  o.camera.width = 64;
  o.camera.height = 48;
  o.camera.fx = o.camera.fy = 40.0;
  o.camera.cx = 32.0;
  o.camera.cy = 24.0;
  o.camera.rate_hz = 2.0;
  o.camera.write_labels = false;
  o.output.write_point_labels = false;
  o.gnss.dropout_rate_per_min = 0.0;
  o.gnss.outlier_probability = 0.0;
  return o;
}

/// The rows of a data.csv (comment lines skipped), split at commas.
std::vector<std::vector<std::string>> Rows(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

double Seconds(const std::string& stamp) {
  return static_cast<double>(std::stoll(stamp) - kT0) * 1e-9;
}

int CountIn(const std::vector<std::vector<std::string>>& rows, double a, double b) {
  int n = 0;
  for (const auto& r : rows) n += Seconds(r[0]) >= a && Seconds(r[0]) < b ? 1 : 0;
  return n;
}

FaultOptions Outage(const std::string& sensor, double start, double duration) {
  FaultOptions f;
  f.sensor = sensor;
  f.start_s = start;
  f.duration_s = duration;
  return f;
}

TEST(SimFaults, OutagesClockJumpAndMultipathShowInTheWrittenFiles) {
  const std::string clean_dir = test::MakeTempDir("faults_clean");
  const std::string dir = test::MakeTempDir("faults");
  SimOptions o = Small();
  GenerateDataset(o, clean_dir);
  o.faults = {Outage("gnss", 3.0, 2.0), Outage("imu", 4.0, 1.0), Outage("lidar", 5.0, 2.0),
              Outage("camera", 6.0, 2.0)};
  FaultOptions jump;
  jump.sensor = "imu";
  jump.kind = "clock_jump";
  jump.start_s = 8.0;
  jump.jump_s = -2.0;
  FaultOptions multipath;
  multipath.kind = "multipath";
  multipath.start_s = 7.0;
  multipath.duration_s = 3.0;
  multipath.offset_m = 4.0;
  o.faults.push_back(jump);
  o.faults.push_back(multipath);
  const DatasetSummary s = GenerateDataset(o, dir);

  const auto gnss = Rows(dir + "/mav0/gnss0/data.csv");
  const auto gnss_clean = Rows(clean_dir + "/mav0/gnss0/data.csv");
  EXPECT_EQ(CountIn(gnss, 3.0, 5.0), 0);
  EXPECT_EQ(CountIn(gnss_clean, 3.0, 5.0), 10);  // 5 Hz
  EXPECT_EQ(gnss.size() + 10, gnss_clean.size());
  EXPECT_EQ(s.gnss_fixes, gnss.size());
  // Multipath: the same epochs, moved by 4 m and more (the walk), accuracy as reported before.
  const core::LocalEnuFrame enu(
      core::Geodetic{o.origin.latitude_deg, o.origin.longitude_deg, o.origin.altitude_m});
  auto enu_of = [&](const std::vector<std::string>& r) {
    return enu.ToEnu(core::Geodetic{std::stod(r[1]), std::stod(r[2]), std::stod(r[3])});
  };
  int moved = 0, same = 0;
  for (const auto& r : gnss) {
    for (const auto& c : gnss_clean) {
      if (c[0] != r[0]) continue;
      const double d = (enu_of(r) - enu_of(c)).head<2>().norm();
      EXPECT_EQ(r[4], c[4]) << "reported accuracy changed at " << r[0];
      const double t = Seconds(r[0]);
      if (t >= 7.0 && t < 10.0) {
        EXPECT_GT(d, 1.0) << t;
        EXPECT_LT(d, 15.0) << t;
        ++moved;
      } else {
        EXPECT_LT(d, 1e-6) << t;
        ++same;
      }
    }
  }
  EXPECT_EQ(moved, 15);
  EXPECT_GT(same, 30);

  // IMU: a 1 s hole at 200 Hz, then from 8 s the stamps are 2 s early (back in time).
  const auto imu = Rows(dir + "/mav0/imu0/data.csv");
  const auto imu_clean = Rows(clean_dir + "/mav0/imu0/data.csv");
  EXPECT_EQ(imu.size() + 200, imu_clean.size());
  EXPECT_EQ(s.imu_samples, imu.size());
  std::size_t back = 0;
  for (std::size_t i = 1; i < imu.size(); ++i) {
    const double dt = Seconds(imu[i][0]) - Seconds(imu[i - 1][0]);
    if (dt < 0.0) {
      EXPECT_NEAR(dt, -2.0 + 0.005, 1e-6);
      EXPECT_NEAR(Seconds(imu[i - 1][0]), 8.0 - 0.005, 1e-6);
      ++back;
    }
  }
  EXPECT_EQ(back, 1u);
  EXPECT_EQ(CountIn(imu, 4.0, 5.0), 0);
  EXPECT_NEAR(Seconds(imu.back()[0]), Seconds(imu_clean.back()[0]) - 2.0, 1e-6);

  // LiDAR and camera: no index rows and no files in their windows.
  const auto lidar = Rows(dir + "/mav0/lidar0/data.csv");
  EXPECT_EQ(CountIn(lidar, 5.0, 7.0), 0);
  EXPECT_EQ(lidar.size() + 10, Rows(clean_dir + "/mav0/lidar0/data.csv").size());
  EXPECT_EQ(s.lidar_scans, lidar.size());
  std::size_t scan_files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/mav0/lidar0/data")) {
    (void)e;
    ++scan_files;
  }
  EXPECT_EQ(scan_files, lidar.size());
  const auto cam = Rows(dir + "/mav0/cam0/data.csv");
  EXPECT_EQ(CountIn(cam, 6.0, 8.0), 0);
  EXPECT_EQ(cam.size() + 4, Rows(clean_dir + "/mav0/cam0/data.csv").size());
  EXPECT_FALSE(std::filesystem::exists(dir + "/mav0/cam1/data/" +
                                       std::to_string(kT0 + 6'000'000'000LL) + ".png"));

  // The ground truth stays complete and the same.
  EXPECT_EQ(Rows(dir + "/mav0/state_groundtruth_estimate0/data.csv"),
            Rows(clean_dir + "/mav0/state_groundtruth_estimate0/data.csv"));
}

TEST(SimFaults, ListLoadsFromYamlAndSetAndRoundTripsThroughTheResolvedConfig) {
  const std::string dir = test::MakeTempDir("faults_yaml");
  const std::string path = dir + "/sim.yaml";
  {
    std::ofstream out(path);
    out << "sim:\n  duration_s: 100\n  faults:\n"
           "    - {sensor: gnss, start_s: 60, duration_s: 30}\n"
           "    - {sensor: imu, kind: clock_jump, start_s: 50, jump_s: -2}\n";
  }
  SimOptions o = LoadSimOptions(path);
  ASSERT_EQ(o.faults.size(), 2u);
  EXPECT_EQ(o.faults[0].sensor, "gnss");
  EXPECT_EQ(o.faults[0].kind, "outage");
  EXPECT_DOUBLE_EQ(o.faults[0].duration_s, 30.0);
  EXPECT_EQ(o.faults[1].kind, "clock_jump");
  EXPECT_DOUBLE_EQ(o.faults[1].jump_s, -2.0);

  // --set replaces the list.
  o = LoadSimOptions(
      path, {core::ParseOverride("sim.faults=[{sensor: lidar, start_s: 1, duration_s: 2}]")});
  ASSERT_EQ(o.faults.size(), 1u);
  EXPECT_EQ(o.faults[0].sensor, "lidar");

  // The resolved config (DIR/config.yaml) reads back to the same list.
  o = LoadSimOptions(path);
  SimConfigFile file{o};
  const std::string resolved = dir + "/resolved.yaml";
  std::ofstream(resolved) << core::WriteYaml(core::VisitOf(file));
  const SimOptions back = LoadSimOptions(resolved);
  ASSERT_EQ(back.faults.size(), 2u);
  EXPECT_EQ(back.faults[1].sensor, "imu");
  EXPECT_DOUBLE_EQ(back.faults[1].start_s, 50.0);
  // The reference lists the item's fields once.
  bool documented = false;
  for (const auto& info : core::ListOptions(core::VisitOf(file)))
    documented = documented || info.key == "sim.faults[].jump_s";
  EXPECT_TRUE(documented);

  // Mistakes name the item.
  auto load_error = [&](const std::string& set) -> std::string {
    try {
      LoadSimOptions(path, {core::ParseOverride(set)});
    } catch (const core::Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(load_error("sim.faults=[{sensor: gps}]").find("gps"), std::string::npos);
  EXPECT_NE(load_error("sim.faults=[{sensor: gnss, strat_s: 3}]").find("start_s"),
            std::string::npos);
  EXPECT_NE(load_error("sim.faults=3").find("list"), std::string::npos);
  SimOptions bad;
  bad.faults = {Outage("lidar", 1.0, 1.0)};
  bad.faults[0].kind = "multipath";
  EXPECT_THROW(CheckFaults(bad.faults), core::Error);
}

}  // namespace
}  // namespace fieldslam::sim
