// `fieldslam demo` end to end, as the Quick start runs it: from a folder without configs/, the
// demo must simulate its embedded canal flight, run the LiDAR-inertial + GNSS estimator over it
// and write every output of `fieldslam run`. The test reads what was written: one pose per
// LiDAR scan of the embedded flight at the scans' stamps, every file complete, the report's
// APE and KITTI drift under bounds, and the report's APE recomputed from trajectory.tum against
// the simulator's ground truth.
// Bounds: APE < 0.15 m and drift < 0.5 %, about twice what the demo prints (README), so a
// regression fails while run-to-run and machine differences do not.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/evaluate.hpp"
#include "io/map_file.hpp"
#include "io/trajectory_io.hpp"
#include "sim/sim_options.hpp"
#include "test/support/files.hpp"

namespace fieldslam {
namespace {

namespace fs = std::filesystem;

constexpr double kApeBoundM = 0.15;
constexpr double kDriftBoundPercent = 0.5;

/// Stamps (ns, first column) of an EuRoC-style data.csv, header lines skipped.
std::vector<std::int64_t> CsvStamps(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::int64_t> stamps;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    stamps.push_back(std::stoll(line.substr(0, line.find(','))));
  }
  return stamps;
}

std::size_t DataLines(const fs::path& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  std::string line;
  while (std::getline(in, line)) n += !line.empty() && line[0] != '#';
  return n;
}

TEST(Demo, RunsTheEstimatorOnTheEmbeddedFlightAndWritesEveryOutput) {
  const fs::path work =
      fs::temp_directory_path() / ("fieldslam_demo_test_" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(work, ec);
  fs::create_directories(work);
  test::RemoveAtExit(work.string());

  // From a folder without configs/: the demo needs nothing but the binary.
  const std::string command =
      "cd '" + work.string() + "' && '" FIELDSLAM_BIN "' demo --out demo > demo.out 2>&1";
  const int status = std::system(command.c_str());
  const std::string console = test::Slurp((work / "demo.out").string());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << console;
  const fs::path dir = work / "demo";

  for (const char* name : {"demo.yaml",
                           "config.yaml",
                           "trajectory.tum",
                           "trajectory_enu.tum",
                           "trajectory_wgs84.csv",
                           "trajectory_utm.csv",
                           "map.fsmap",
                           "timing.json",
                           "diagnostics.json",
                           "report.json",
                           "report.md",
                           "report.html",
                           "run.log",
                           "dataset/groundtruth.tum",
                           "dataset/mav0/lidar0/data.csv",
                           "dataset/mav0/imu0/data.csv",
                           "dataset/mav0/gnss0/data.csv",
                           "dataset/ground_truth/water_polygon.geojson",
                           "point_map.ply",
                           "point_map.pcd",
                           "water_points.ply",
                           "water_layer.geojson",
                           "water_profile.csv",
                           "water_profile.svg",
                           "water_topview.svg",
                           "water_control.csv",
                           "water_obstacles.csv",
                           "water_path.csv",
                           "water_score.json"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / name) && fs::file_size(dir / name) > 0)
        << name << " missing or empty";
  }
  for (const auto& entry : fs::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos)
        << "temporary file left: " << entry.path();
  }
  // The synthetic estimate of the former demo is gone.
  EXPECT_FALSE(fs::exists(dir / "estimate.tum"));

  // The experiment as written, and as resolved by the run: both load strictly.
  const sim::SimOptions flight = sim::LoadSimOptions((dir / "demo.yaml").string());
  const sim::SimOptions resolved = sim::LoadSimOptions((dir / "config.yaml").string());
  EXPECT_EQ(flight.duration_s, resolved.duration_s);
  ASSERT_TRUE(flight.lidar.enabled);

  // One pose per LiDAR scan of the flight, at the scans' stamps, finite, in order.
  const auto scans = CsvStamps(dir / "dataset/mav0/lidar0/data.csv");
  const auto expected =
      static_cast<std::size_t>(std::llround(flight.duration_s * flight.lidar.rate_hz));
  EXPECT_EQ(scans.size(), expected);
  const io::TrajectoryTable trajectory = io::ReadTum((dir / "trajectory.tum").string());
  ASSERT_EQ(trajectory.size(), scans.size());
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    ASSERT_EQ(trajectory.stamps_ns[i], scans[i]) << "pose " << i;
    ASSERT_TRUE(trajectory.poses[i].allFinite()) << "pose " << i;
  }
  // The map: one keyframe per keyframe the diagnostics count, georeferenced (GNSS).
  const io::SavedMap map = io::ReadMap((dir / "map.fsmap").string());
  EXPECT_GT(map.keyframes.size(), 100u);
  EXPECT_TRUE(map.georeference);
  EXPECT_EQ(DataLines(dir / "trajectory_wgs84.csv"), trajectory.size() + 1);  // + header
  EXPECT_EQ(DataLines(dir / "trajectory_utm.csv"), trajectory.size() + 1);

  // The report: APE over every pose, KITTI drift, both under their bounds.
  const auto report = nlohmann::json::parse(test::Slurp((dir / "report.json").string()));
  const auto& estimate = report.at("estimates").at(0);
  const double ape = estimate.at("ape").at("stats").at("rmse").get<double>();
  const double drift = estimate.at("kitti_drift").at("t_drift_percent").get<double>();
  std::printf("demo: APE rmse %.4f m over %zu poses, KITTI drift %.4f %%\n", ape, trajectory.size(),
              drift);
  EXPECT_EQ(estimate.at("ape").at("stats").at("count").get<std::size_t>(), trajectory.size());
  EXPECT_LT(ape, kApeBoundM);
  EXPECT_LT(drift, kDriftBoundPercent);

  // The report is about trajectory.tum: its APE recomputed against the simulator's TUM ground
  // truth (the report used the EuRoC copy of the same truth).
  eval::EvalOptions options;
  options.alignment.mode = eval::AlignmentMode::kSE3;
  const eval::EvalResult recomputed =
      eval::Evaluate(io::ReadTum((dir / "dataset/groundtruth.tum").string()), trajectory, options);
  EXPECT_EQ(recomputed.stats.count, trajectory.size());
  EXPECT_NEAR(recomputed.stats.rmse, ape, 1e-3);

  // Timing: wall and CPU time of the estimation, and the console summary.
  const auto timing = nlohmann::json::parse(test::Slurp((dir / "timing.json").string()));
  EXPECT_GT(timing.at("wall_time_s").get<double>(), 0.0);
  EXPECT_GT(timing.at("cpu_time_s").get<double>(), 0.0);
  // The layers: the water layer scored against the simulator's canal layers, in the report.
  const auto water = nlohmann::json::parse(test::Slurp((dir / "water_score.json").string()));
  std::printf("demo: water width error %.3f m, height error %.3f m, path %.3f m RMS\n",
              water.at("mean_abs_width_error_m").get<double>(),
              water.at("mean_abs_height_error_m").get<double>(),
              water.at("path_rms_m").get<double>());
  EXPECT_GT(water.at("wet_scored").get<int>(), 20);
  EXPECT_LT(water.at("mean_abs_width_error_m").get<double>(), 0.10);
  EXPECT_LT(water.at("mean_abs_height_error_m").get<double>(), 0.05);
  ASSERT_TRUE(report.contains("layers"));
  EXPECT_EQ(report.at("layers").size(), 2u);
  const std::string html = test::Slurp((dir / "report.html").string());
  EXPECT_NE(html.find("Layer: water"), std::string::npos);
  EXPECT_NE(html.find("Canal profile along the path"), std::string::npos);
  for (const char* line :
       {"APE (SE(3)-aligned) rmse", "KITTI drift", "ms per frame",
        "layer water:", "water vs ground truth: width error", "report: demo/report.html"}) {
    EXPECT_NE(console.find(line), std::string::npos) << "no '" << line << "' in\n" << console;
  }
}

}  // namespace
}  // namespace fieldslam
