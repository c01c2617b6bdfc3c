// The plant stage on the simulator's sonar field (configs/sim_field_sonar.yaml): a gantry raster
// scan with the sonar over three crop rows, the sonar's points from the dataset's poses (a
// gantry's axis encoders; docs/VEGETATION.md says why not an estimated run), then the pipeline.
// Scored against ground_truth/plants.csv on seeds 1-5 (looked at while tuning) and 6, 7 (never
// run while tuning): every crop detected, plant position RMSE <= 1.5 cm, weeds off the rows
// called weeds, crops called crops, liquid saving within 2 points of the ground truth's.
// A crop whose canopy comes closer to a weed's than the clustering gap (4 cm: the plants touch,
// one cluster for any sensor) is not separable by the paper's method; such crops are counted
// and printed, and left out of the detection and RMSE asserts (seed 5 has one: its cluster's
// centroid lies 8 cm off, between crop and weed).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/logger.hpp"
#include "mappers/vegetation/plant_pipeline.hpp"
#include "mappers/vegetation/plant_sonar.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"
#include "test/support/data.hpp"

namespace fieldslam::mappers::vegetation {
namespace {

namespace fs = std::filesystem;

struct TruthPlant {
  bool crop = false;
  int row = -1;
  Eigen::Vector2d xy;
  double radius_m = 0.0;
};

std::vector<TruthPlant> ReadTruth(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  std::vector<TruthPlant> out;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string cell[8];
    for (auto& c : cell) std::getline(s, c, ',');
    TruthPlant p;
    p.crop = cell[1] == "crop";
    p.row = std::stoi(cell[2]);
    p.xy = Eigen::Vector2d(std::stod(cell[3]), std::stod(cell[4]));
    p.radius_m = std::stod(cell[7]);
    out.push_back(p);
  }
  return out;
}

// Index of the detected plant nearest `xy` within `radius`, or -1.
int Nearest(const PlantResult& r, const Eigen::Vector2d& xy, double radius) {
  int best = -1;
  double d_best = radius;
  for (const Plant& p : r.plants) {
    const double d = (p.centroid.head<2>() - xy).norm();
    if (d < d_best) {
      d_best = d;
      best = p.id;
    }
  }
  return best;
}

// True when a weed's canopy comes within `gap` of the crop's (canopy discs in x-y).
bool TouchesWeed(const TruthPlant& crop, const std::vector<TruthPlant>& truth, double gap) {
  for (const TruthPlant& w : truth) {
    if (!w.crop && (w.xy - crop.xy).norm() - w.radius_m - crop.radius_m < gap) return true;
  }
  return false;
}

// The liquid saving the ground truth gives: its crops as targets, rows found the same way.
double TruthSaving(const std::vector<TruthPlant>& truth, const PlantOptions& o) {
  std::vector<Eigen::Vector2d> xy;
  for (const auto& t : truth)
    if (t.crop) xy.push_back(t.xy);
  std::vector<int> row_of;
  const std::vector<PlantRow> rows = FindRows(xy, o.rows, &row_of, nullptr);
  std::vector<SprayTarget> targets;
  for (std::size_t i = 0; i < xy.size(); ++i)
    targets.push_back({row_of[i], SprayTargetOf(xy[i], o.spray, o.rows.direction_deg)});
  return PlanSpray(rows, targets, o.spray, o.rows.direction_deg).liquid_saving_percent;
}

void ScoreSeed(int seed) {
  const std::string dir = test::MakeTempDir("plant_sonar_sim_" + std::to_string(seed));
  sim::SimOptions sim_options =
      sim::LoadSimOptions(std::string(FIELDSLAM_SOURCE_DIR) + "/configs/sim_field_sonar.yaml",
                          {{"sim.seed", std::to_string(seed)}});
  sim::GenerateDataset(sim_options, dir);
  core::MemoryLogger logger;
  const PlantOptions options;  // the defaults: the paper's parameters
  const std::vector<Eigen::Vector3d> points = SonarPoints(dir, "", options, logger);
  std::vector<Eigen::Vector3f> local;
  for (const auto& p : points) local.push_back(p.cast<float>());
  const PlantResult r = DetectPlants(local, options, logger);
  ASSERT_TRUE(r.status.empty()) << r.status;
  WritePlantOutputs(dir, r, options, terrain::LocalCrs("simulator world"), DatasetEnuOrigin(dir));

  const std::vector<TruthPlant> truth = ReadTruth(fs::path(dir) / "ground_truth/plants.csv");
  const double row_spacing = sim_options.field.row_spacing_m;
  double sum2 = 0.0;
  int crops = 0, found = 0, crop_as_weed = 0, weeds_off_rows = 0, weed_as_crop = 0;
  int touching = 0;
  for (const TruthPlant& t : truth) {
    const int k = Nearest(r, t.xy, 0.05);
    if (t.crop && TouchesWeed(t, truth, options.cluster_gap_m)) {
      ++touching;
      continue;
    }
    if (t.crop) {
      ++crops;
      if (k < 0) continue;
      ++found;
      sum2 += (r.plants[static_cast<std::size_t>(k)].centroid.head<2>() - t.xy).squaredNorm();
      crop_as_weed += r.plants[static_cast<std::size_t>(k)].crop ? 0 : 1;
      continue;
    }
    // A weed clear of every row line (its canopy outside the row band) must not be a crop.
    const double row_y = std::round(t.xy.y() / row_spacing) * row_spacing;
    if (std::abs(t.xy.y() - row_y) < options.rows.half_width_m + t.radius_m) continue;
    if (k < 0 || (r.plants[static_cast<std::size_t>(k)].centroid.head<2>() - t.xy).norm() > 0.03)
      continue;
    ++weeds_off_rows;
    weed_as_crop += r.plants[static_cast<std::size_t>(k)].crop ? 1 : 0;
  }
  const double rmse = found ? std::sqrt(sum2 / found) : NAN;
  const double truth_saving = TruthSaving(truth, options);
  std::cout << "seed " << seed << ": " << found << "/" << crops << " separable crops (" << touching
            << " touching a weed), RMSE " << rmse * 100.0 << " cm, " << r.plants.size()
            << " plants (" << r.crops << " crops, " << r.weeds << " weeds), weeds off rows seen "
            << weeds_off_rows << " (as crop " << weed_as_crop << "), liquid saving "
            << r.spray.liquid_saving_percent << " % (truth " << truth_saving << " %), "
            << points.size() << " sonar points, " << r.seconds << " s\n";
  EXPECT_EQ(found, crops) << "seed " << seed;
  EXPECT_LE(rmse, 0.015) << "seed " << seed;
  EXPECT_EQ(crop_as_weed, 0) << "seed " << seed;
  EXPECT_EQ(weed_as_crop, 0) << "seed " << seed;
  EXPECT_EQ(r.rows.size(), static_cast<std::size_t>(sim_options.field.rows)) << "seed " << seed;
  EXPECT_NEAR(r.spray.liquid_saving_percent, truth_saving, 2.0) << "seed " << seed;
  if (std::getenv("FIELDSLAM_KEEP_TEST_DATA") == nullptr) fs::remove_all(dir);
}

TEST(PlantSonarSim, Seed1) { ScoreSeed(1); }
TEST(PlantSonarSim, Seed2) { ScoreSeed(2); }
TEST(PlantSonarSim, Seed3) { ScoreSeed(3); }
TEST(PlantSonarSim, Seed4) { ScoreSeed(4); }
TEST(PlantSonarSim, Seed5) { ScoreSeed(5); }
TEST(PlantSonarSim, Seed6HeldOut) { ScoreSeed(6); }
TEST(PlantSonarSim, Seed7HeldOut) { ScoreSeed(7); }

}  // namespace
}  // namespace fieldslam::mappers::vegetation
