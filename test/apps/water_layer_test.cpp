// The water layer end to end, as a user runs it: the paper's two canals simulated (7.1 m x 3.1 m
// over 600 m; 4 m x 1.8 m over 270 m with a dry stretch at 120-150 m), `fieldslam run` with
// configs/canal_water.yaml (the estimator's own poses, LiDAR-inertial + GNSS), and the layer
// scored against the simulator's ground truth layers (water_score.json; eval/water_metrics.hpp).
// Three seeds per canal; seed 5 was never used while choosing the water layer's defaults.
// Bounds: mean |width error| <= 0.10 m, mean |height error| <= 0.05 m, floating
// objects recall >= 90 % with <= 10 % false alarms, the path within 0.5 m RMS of the centerline,
// the dry stretch reported dry with no width.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

namespace fieldslam {
namespace {

namespace fs = std::filesystem;

struct Flight {
  const char* name;
  const char* sim_config;
  int seed;
  const char* sets;  // extra simulator settings
};

std::ostream& operator<<(std::ostream& os, const Flight& f) {
  return os << f.name << "_seed" << f.seed;
}

// The big canal: 60 s out along it (220 m); the small one: 50 s out across the dry stretch.
constexpr const char* kBig = " --set sim.duration_s=60 --set sim.trajectory.return_to_start=false";
constexpr const char* kSmall =
    " --set sim.duration_s=50 --set sim.trajectory.return_to_start=false";

int RunCommand(const std::string& command, const fs::path& log) {
  return std::system((command + " > " + log.string() + " 2>&1").c_str());
}

class WaterLayer : public ::testing::TestWithParam<Flight> {};

TEST_P(WaterLayer, MeetsThePapersBoundsWithTheEstimatorsPoses) {
  const Flight& f = GetParam();
  const fs::path work =
      fs::temp_directory_path() / ("fieldslam_water_" + std::string(f.name) +
                                   std::to_string(f.seed) + "_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const std::string bin = FIELDSLAM_BIN;
  const std::string src = FIELDSLAM_SOURCE_DIR;
  ASSERT_EQ(RunCommand(bin + " --quiet simulate --config " + src + "/configs/" + f.sim_config +
                           " --out " + (work / "data").string() + " --set sim.seed=" +
                           std::to_string(f.seed) + " --set sim.camera.enabled=false" + f.sets,
                       work / "simulate.log"),
            0);
  ASSERT_EQ(
      RunCommand(bin + " --quiet run --config " + src + "/configs/canal_water.yaml --dataset " +
                     (work / "data").string() + " --out " + (work / "run").string(),
                 work / "run.log"),
      0)
      << std::ifstream(work / "run.log").rdbuf();
  for (const char* file :
       {"point_map.ply", "point_map.pcd", "water_points.ply", "water_layer.geojson",
        "water_profile.csv", "water_profile.svg", "water_topview.svg", "water_control.csv",
        "water_obstacles.csv", "water_path.csv", "water_score.json", "report.html"})
    EXPECT_GT(fs::file_size(work / "run" / file), 0u) << file;
  std::ifstream in(work / "run" / "water_score.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  std::cout << f << ": " << s.dump() << "\n";
  EXPECT_GE(s["wet_scored"].get<int>(), 10);
  EXPECT_LE(s["mean_abs_width_error_m"].get<double>(), 0.10);
  EXPECT_LE(s["mean_abs_height_error_m"].get<double>(), 0.05);
  EXPECT_LE(s["path_rms_m"].get<double>(), 0.5);
  if (s["floating_in_view"].get<int>() > 0) {
    EXPECT_GE(s["recall_pct"].get<double>(), 90.0);
  }
  EXPECT_LE(s["false_alarm_pct"].get<double>(), 10.0);
  if (std::string(f.name) == "small") {
    EXPECT_GE(s["truly_dry"].get<int>(), 2);
    EXPECT_EQ(s["dry_reported_dry"].get<int>(), s["truly_dry"].get<int>());
    EXPECT_EQ(s["dry_with_width"].get<int>(), 0);
  }
  if (!HasFailure()) fs::remove_all(work);
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The mapper thread sees the estimator's revisions at whatever moment it gets to a keyframe; the
// layer must not depend on that. A queue of one keyframe (the estimator waits on the mappers at
// every keyframe) interleaves the two threads otherwise than the default queue of 512.
TEST(WaterLayerRuns, TheLayerDoesNotDependOnTheMapperThreadsTiming) {
  const fs::path work =
      fs::temp_directory_path() / ("fieldslam_water_twice_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const std::string bin = FIELDSLAM_BIN;
  const std::string src = FIELDSLAM_SOURCE_DIR;
  ASSERT_EQ(RunCommand(bin + " --quiet simulate --config " + src +
                           "/configs/sim_canal_small.yaml --out " + (work / "data").string() +
                           " --set sim.seed=3 --set sim.camera.enabled=false" + kSmall,
                       work / "simulate.log"),
            0);
  const std::string run = bin + " --quiet run --config " + src +
                          "/configs/canal_water.yaml --dataset " + (work / "data").string();
  ASSERT_EQ(RunCommand(run + " --out " + (work / "a").string(), work / "a.log"), 0);
  ASSERT_EQ(RunCommand(run + " --out " + (work / "b").string() + " --set mapping.queue_size=1",
                       work / "b.log"),
            0);
  for (const char* file : {"water_profile.csv", "water_path.csv", "water_layer.geojson",
                           "water_obstacles.csv", "point_map.pcd"}) {
    const std::string a = Slurp(work / "a" / file);
    EXPECT_FALSE(a.empty()) << file;
    EXPECT_TRUE(a == Slurp(work / "b" / file)) << file << " differs between the two runs";
  }
  if (!HasFailure()) fs::remove_all(work);
}

INSTANTIATE_TEST_SUITE_P(PapersCanals, WaterLayer,
                         ::testing::Values(Flight{"big", "sim_canal.yaml", 1, kBig},
                                           Flight{"big", "sim_canal.yaml", 2, kBig},
                                           Flight{"big", "sim_canal.yaml", 5, kBig},
                                           Flight{"small", "sim_canal_small.yaml", 1, kSmall},
                                           Flight{"small", "sim_canal_small.yaml", 2, kSmall},
                                           Flight{"small", "sim_canal_small.yaml", 5, kSmall}),
                         [](const ::testing::TestParamInfo<Flight>& i) {
                           return std::string(i.param.name) + "_seed" +
                                  std::to_string(i.param.seed);
                         });

}  // namespace
}  // namespace fieldslam
