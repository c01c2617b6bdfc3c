// The semantic map end to end, as a user runs it: a simulated forest flight (8 s under the
// canopy, configs/sim_forest.yaml) with rendered label images, `fieldslam run` with
// configs/forest_semantic.yaml (the estimator's own LiDAR-inertial poses), and the map scored
// against the simulator's per-point labels (semantic_score.json; eval/semantic_metrics.hpp).
//   - Clean labels, seeds 1 (tuned on), 2 and 3 (never tuned on): voxel label accuracy >= 95 %
//     and fuel IoU >= 0.90 with the truth placed by the run's trajectory (the labels and their
//     fusion alone); the score with the true trajectory (localization error included) printed.
//   - 20 % of label pixels corrupted (sim.camera.label_noise_fraction), seed 4, 15 s, with
//     GNSS (configs/lidar_inertial_gnss.yaml + the semantic mapper: georeferenced, so the fuel
//     grid is also a GeoTIFF): Bayesian fusion beats highest-confidence fusion in accuracy and
//     fuel IoU.
//   - The classical labeler (colour images, no label images) on the same flight: fuel IoU
//     >= 0.70, below the label images' because excess green cannot tell a leaf from a blade of
//     grass at a voxel's edge and the local ground estimate of one scan is coarse.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace fieldslam {
namespace {

namespace fs = std::filesystem;

int RunCommand(const std::string& command, const fs::path& log) {
  return std::system((command + " > " + log.string() + " 2>&1").c_str());
}

fs::path Work(const std::string& name) {
  const fs::path work =
      fs::temp_directory_path() / ("fieldslam_semantic_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  return work;
}

void Simulate(const fs::path& work, int seed, const std::string& sets, int seconds = 8) {
  const std::string src = FIELDSLAM_SOURCE_DIR;
  ASSERT_EQ(RunCommand(std::string(FIELDSLAM_BIN) + " --quiet simulate --config " + src +
                           "/configs/sim_forest.yaml --out " + (work / "data").string() +
                           " --set sim.duration_s=" + std::to_string(seconds) +
                           " --set sim.seed=" + std::to_string(seed) + sets,
                       work / "simulate.log"),
            0)
      << std::ifstream(work / "simulate.log").rdbuf();
}

nlohmann::json RunSemantic(const fs::path& work, const std::string& name, const std::string& sets,
                           const std::string& config = "forest_semantic.yaml") {
  const std::string src = FIELDSLAM_SOURCE_DIR;
  const fs::path out = work / name;
  const int rc = RunCommand(std::string(FIELDSLAM_BIN) + " --quiet run --config " + src +
                                "/configs/" + config + " --dataset " + (work / "data").string() +
                                " --out " + out.string() + sets,
                            work / (name + ".log"));
  EXPECT_EQ(rc, 0) << std::ifstream(work / (name + ".log")).rdbuf();
  std::ifstream in(out / "semantic_score.json");
  if (!in) {
    ADD_FAILURE() << "no semantic_score.json in " << out;
    return nlohmann::json::object();
  }
  return nlohmann::json::parse(in);
}

double FuelIou(const nlohmann::json& s) { return s["classes"]["fuel"]["iou"].get<double>(); }

std::string Ious(const nlohmann::json& s) {
  std::string text;
  for (const auto& [name, c] : s["classes"].items())
    text += " " + name + " " + std::to_string(c["iou"].get<double>()).substr(0, 5);
  return text;
}

class SemanticMap : public ::testing::TestWithParam<int> {};

TEST_P(SemanticMap, LabelImagesGiveTheFuelMapWithTheEstimatorsPoses) {
  const int seed = GetParam();
  const fs::path work = Work("seed" + std::to_string(seed));
  Simulate(work, seed, "");
  const nlohmann::json s = RunSemantic(work, "run", "");
  ASSERT_TRUE(s.contains("classes"));
  for (const char* file :
       {"semantic_voxels.ply", "semantic_classes.csv", "semantic_fuel_density.png", "report.html"})
    EXPECT_GT(fs::file_size(work / "run" / file), 0u) << file;
  std::cout << "seed " << seed << ": voxel accuracy " << s["accuracy"] << " of " << s["scored"]
            << " voxels, IoU" << Ious(s) << "\n  with the true trajectory: accuracy "
            << s["world"]["accuracy"] << ", IoU" << Ious(s["world"]) << "\n";
  EXPECT_GE(s["scored"].get<double>(), 0.95 * s["voxels"].get<double>());
  EXPECT_GE(s["accuracy"].get<double>(), 0.95);
  EXPECT_GE(FuelIou(s), 0.90);
  if (!HasFailure()) fs::remove_all(work);
}

INSTANTIATE_TEST_SUITE_P(Forest, SemanticMap, ::testing::Values(1, 2, 3),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return "seed" + std::to_string(i.param);
                         });

TEST(SemanticMapNoise, BayesianFusionBeatsHighestConfidenceAndTheClassicalLabelerIsReported) {
  const fs::path work = Work("noise");
  // 15 s: the flight passes gnss.alignment_min_travel_m (20 m) after its 2 s rest, so the run is
  // georeferenced and writes the GeoTIFF.
  Simulate(work, 4, " --set sim.camera.label_noise_fraction=0.2 --set sim.camera.write_color=true",
           15);
  const std::string gnss = "lidar_inertial_gnss.yaml";
  const std::string semantic =
      " --set mapping.mappers=[point_map,semantic] --set dataset.labels=true";
  const nlohmann::json bayes = RunSemantic(work, "bayesian", semantic, gnss);
  const nlohmann::json max =
      RunSemantic(work, "max", semantic + " --set semantic.fusion=max_confidence", gnss);
  const nlohmann::json classical = RunSemantic(
      work, "classical",
      semantic +
          " --set semantic.source=classical --set dataset.labels=false --set dataset.color=true",
      gnss);
  for (const char* run : {"bayesian", "max", "classical"})
    EXPECT_TRUE(fs::exists(work / run / "semantic_fuel_density.tif"))
        << run << ": not georeferenced";
  ASSERT_TRUE(bayes.contains("classes") && max.contains("classes") &&
              classical.contains("classes"));
  std::cout << "20 % corrupted label pixels, seed 4, 15 s with GNSS:\n  bayesian: accuracy "
            << bayes["accuracy"] << ", IoU" << Ious(bayes) << "\n  max confidence: accuracy "
            << max["accuracy"] << ", IoU" << Ious(max)
            << "\nclassical labeler (colour images): accuracy " << classical["accuracy"] << ", IoU"
            << Ious(classical) << "\n  with the true trajectory: IoU" << Ious(classical["world"])
            << "\n";
  EXPECT_GT(bayes["accuracy"].get<double>(), max["accuracy"].get<double>() + 0.01);
  EXPECT_GT(FuelIou(bayes), FuelIou(max));
  EXPECT_GE(FuelIou(classical), 0.70);
  EXPECT_GE(classical["accuracy"].get<double>(), 0.90);
  if (!HasFailure()) fs::remove_all(work);
}

}  // namespace
}  // namespace fieldslam
