// The plant stage on the simulator's sonar field (configs/sim_field_sonar.yaml): a gantry raster
// scan with the sonar over three crop rows, the sonar's points from the dataset's poses (a
// gantry's axis encoders; docs/VEGETATION.md says why not an estimated run), then the pipeline.
// Scored against ground_truth/plants.csv: every crop detected (a plant within 5 cm), plant
// position RMSE <= 1.5 cm, crops called crops, every weed the sonar can see with a plant of its
// own (also a weed touching a crop: the split at jumps, plant_split.hpp), weeds off the rows
// called weeds, liquid saving within 2 points of the ground truth's. Seeds 1-7 were looked at
// while tuning (5 has the weeds touching crops that the jump split was made for); 8 and 9 were
// never run before the method was fixed (held out).
#include <gtest/gtest.h>

#include <algorithm>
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
  double height_m = 0.0;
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
    p.height_m = std::stod(cell[6]);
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

struct Score {
  int crops = 0, found = 0, crop_as_weed = 0;
  double sum2 = 0.0;
  int weeds = 0, weeds_separate = 0, weeds_off_rows = 0, weed_as_crop = 0;
};

// Every crop: the nearest plant within 5 cm (its match), its error, called crop. Returns the
// plants matched to crops.
std::vector<int> ScoreCrops(const std::vector<TruthPlant>& truth, const PlantResult& r, Score& s) {
  std::vector<int> matched;
  for (const TruthPlant& t : truth) {
    if (!t.crop) continue;
    ++s.crops;
    const int k = Nearest(r, t.xy, 0.05);
    if (k < 0) continue;
    ++s.found;
    matched.push_back(k);
    s.sum2 += (r.plants[static_cast<std::size_t>(k)].centroid.head<2>() - t.xy).squaredNorm();
    s.crop_as_weed += r.plants[static_cast<std::size_t>(k)].crop ? 0 : 1;
  }
  return matched;
}

// Weeds separated from crops. A weed the sonar can see (its top 1 cm above the ground band, its
// centre inside the raster, not under a crop's canopy: centre farther from every crop's than
// that crop's radius) must have a plant of its own: the nearest within its canopy radius (at
// least 3 cm), matched to no crop. A weed clear of every row line (canopy outside the row band)
// must not be called crop.
void ScoreWeeds(const std::vector<TruthPlant>& truth, const PlantResult& r,
                const std::vector<int>& matched, const sim::SimOptions& sim_options,
                const PlantOptions& options, Score& s) {
  const auto& f = sim_options.field;
  const double m = std::min(f.scan_margin_m, f.margin_m);
  const double width = (f.rows - 1) * f.row_spacing_m;
  for (const TruthPlant& t : truth) {
    if (t.crop) continue;
    const bool inside =
        t.xy.x() > -m && t.xy.x() < f.row_length_m + m && t.xy.y() > -m && t.xy.y() < width + m;
    const bool under_crop = std::any_of(truth.begin(), truth.end(), [&](const TruthPlant& c) {
      return c.crop && (c.xy - t.xy).norm() < c.radius_m;
    });
    if (inside && !under_crop && t.height_m > options.ransac_threshold_m + 0.01) {
      ++s.weeds;
      const int k = Nearest(r, t.xy, std::max(0.03, t.radius_m));
      s.weeds_separate +=
          k >= 0 && std::find(matched.begin(), matched.end(), k) == matched.end() ? 1 : 0;
    }
    const double row_y = std::round(t.xy.y() / f.row_spacing_m) * f.row_spacing_m;
    if (std::abs(t.xy.y() - row_y) < options.rows.half_width_m + t.radius_m) continue;
    const int k = Nearest(r, t.xy, 0.03);
    if (k < 0) continue;
    ++s.weeds_off_rows;
    s.weed_as_crop += r.plants[static_cast<std::size_t>(k)].crop ? 1 : 0;
  }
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
  Score s;
  ScoreWeeds(truth, r, ScoreCrops(truth, r, s), sim_options, options, s);
  const double rmse = s.found ? std::sqrt(s.sum2 / s.found) : NAN;
  const double truth_saving = TruthSaving(truth, options);
  std::cout << "seed " << seed << ": " << s.found << "/" << s.crops << " crops, RMSE "
            << rmse * 100.0 << " cm, " << r.plants.size() << " plants (" << r.crops << " crops, "
            << r.weeds << " weeds), visible weeds with a plant of their own " << s.weeds_separate
            << "/" << s.weeds << ", weeds off rows seen " << s.weeds_off_rows << " (as crop "
            << s.weed_as_crop << "), liquid saving " << r.spray.liquid_saving_percent
            << " % (truth " << truth_saving << " %), " << points.size() << " sonar points, "
            << r.seconds << " s\n";
  EXPECT_EQ(s.found, s.crops) << "seed " << seed;
  EXPECT_LE(rmse, 0.015) << "seed " << seed;
  EXPECT_EQ(s.crop_as_weed, 0) << "seed " << seed;
  EXPECT_EQ(s.weeds_separate, s.weeds) << "seed " << seed;
  EXPECT_EQ(s.weed_as_crop, 0) << "seed " << seed;
  EXPECT_EQ(r.rows.size(), static_cast<std::size_t>(sim_options.field.rows)) << "seed " << seed;
  EXPECT_NEAR(r.spray.liquid_saving_percent, truth_saving, 2.0) << "seed " << seed;
  if (std::getenv("FIELDSLAM_KEEP_TEST_DATA") == nullptr) fs::remove_all(dir);
}

TEST(PlantSonarSim, Seed1) { ScoreSeed(1); }
TEST(PlantSonarSim, Seed2) { ScoreSeed(2); }
TEST(PlantSonarSim, Seed3) { ScoreSeed(3); }
TEST(PlantSonarSim, Seed4) { ScoreSeed(4); }
TEST(PlantSonarSim, Seed5) { ScoreSeed(5); }
TEST(PlantSonarSim, Seed6) { ScoreSeed(6); }
TEST(PlantSonarSim, Seed7) { ScoreSeed(7); }
TEST(PlantSonarSim, Seed8HeldOut) { ScoreSeed(8); }
TEST(PlantSonarSim, Seed9HeldOut) { ScoreSeed(9); }

}  // namespace
}  // namespace fieldslam::mappers::vegetation
