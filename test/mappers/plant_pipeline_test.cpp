// mappers/vegetation/plant_pipeline.hpp on synthetic clouds: domes on a noisy plane in two rows
// plus weeds between them; rows, spray plan and liquid saving; the bad inputs (no points, no
// ground, one cluster of everything, no plants) give empty results and outputs that say why.
#include "mappers/vegetation/plant_pipeline.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "mappers/vegetation/plant_sonar.hpp"
#include "mappers/vegetation/plant_split.hpp"
#include "test/support/data.hpp"

namespace fieldslam::mappers::vegetation {
namespace {

namespace fs = std::filesystem;

// A 1 cm grid of soil points (noise 3 mm) over [0, lx] x [-0.4, ly], with domes (radius r,
// height h) whose top surfaces replace the soil under them.
struct Scene {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector2d> crops, weeds;
};

Scene MakeScene(double lx, double ly, unsigned seed) {
  Scene s;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.003);
  struct Dome {
    Eigen::Vector2d c;
    double r, h;
  };
  std::vector<Dome> domes;
  for (int row = 0; row < 2; ++row) {
    for (double x = 0.1; x < lx - 0.05; x += 0.15) {
      domes.push_back({{x, 0.5 * row}, 0.03, 0.15});
      s.crops.push_back({x, 0.5 * row});
    }
  }
  for (const Eigen::Vector2d& w : {Eigen::Vector2d(0.33, 0.25), Eigen::Vector2d(0.81, 0.22)}) {
    domes.push_back({w, 0.025, 0.08});
    s.weeds.push_back(w);
  }
  for (double x = 0.0; x <= lx; x += 0.01) {
    for (double y = -0.4; y <= ly; y += 0.01) {
      double z = 0.0;
      for (const Dome& d : domes) {
        const double q = (Eigen::Vector2d(x, y) - d.c).squaredNorm() / (d.r * d.r);
        if (q < 1.0) z = std::max(z, d.h * std::sqrt(1.0 - q));
      }
      s.points.emplace_back(x, y, z + noise(rng));
    }
  }
  return s;
}

TEST(PlantPipeline, FindsEveryPlantInRowsAndTheWeedsBetween) {
  const Scene scene = MakeScene(1.2, 0.9, 7);
  core::MemoryLogger logger;
  PlantOptions options;
  const PlantResult r = DetectPlants(scene.points, options, logger);
  ASSERT_TRUE(r.status.empty()) << r.status;
  ASSERT_TRUE(r.has_ground);
  EXPECT_GT(r.ground_plane.z(), 0.99);
  ASSERT_EQ(r.plants.size(), scene.crops.size() + scene.weeds.size());
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_NEAR(r.rows[0].offset_m, 0.0, 0.005);
  EXPECT_NEAR(r.rows[1].offset_m, 0.5, 0.005);
  EXPECT_EQ(r.crops, scene.crops.size());
  EXPECT_EQ(r.weeds, scene.weeds.size());
  for (const Eigen::Vector2d& c : scene.crops) {
    const auto it = std::min_element(r.plants.begin(), r.plants.end(), [&](auto& a, auto& b) {
      return (a.centroid.template head<2>() - c).norm() <
             (b.centroid.template head<2>() - c).norm();
    });
    EXPECT_LT((it->centroid.head<2>() - c).norm(), 0.005);
    EXPECT_TRUE(it->crop);
    EXPECT_NEAR(it->height_m, 0.15, 0.02);
    EXPECT_NEAR(it->spray_target.x() - it->centroid.x(), 0.03, 1e-9);
    EXPECT_NEAR(it->spray_target.y() - it->centroid.y(), 0.04, 1e-9);
  }
  // n crops per row 0.15 m apart, 5 cm footprint: a row wets n x 5 cm of (n - 1) x 15 + 5 cm.
  const std::size_t n = scene.crops.size() / 2;
  const double per_row = static_cast<double>(n - 1) * 0.15 + 0.05;
  EXPECT_NEAR(r.spray.continuous_length_m, 2 * per_row, 0.01);
  EXPECT_NEAR(r.spray.sprayed_length_m, 2.0 * static_cast<double>(n) * 0.05, 1e-9);
  EXPECT_NEAR(r.spray.liquid_saving_percent,
              100.0 * (1.0 - static_cast<double>(n) * 0.05 / per_row), 0.5);
  ASSERT_EQ(r.spray.events.size(), 2u * 2u * n);
  EXPECT_DOUBLE_EQ(r.spray.events.front().time_s, 0.0);
  EXPECT_TRUE(r.spray.events.front().on);

  const std::string dir = test::MakeTempDir("plant_pipeline_outputs");
  const LayerOutput out = WritePlantOutputs(dir, r, options, terrain::LocalCrs("test"));
  EXPECT_EQ(out.files.size(), 5u);
  for (const auto& f : out.files) EXPECT_TRUE(fs::exists(f)) << f;
  std::ifstream csv(fs::path(dir) / "plants.csv");
  std::string line;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 1 + static_cast<int>(r.plants.size()));
  std::ifstream plan(fs::path(dir) / "spray_plan.csv");
  std::getline(plan, line);
  EXPECT_EQ(line, "time_s,valve,state,along_m");
}

TEST(PlantPipeline, GivenRowOffsetsAndWeedTargets) {
  const Scene scene = MakeScene(1.0, 0.9, 3);
  core::MemoryLogger logger;
  PlantOptions options;
  options.rows.offsets_m = {0.5, 0.0, 1.0};  // the third row holds no plant: dropped
  options.spray.target = "weed";
  const PlantResult r = DetectPlants(scene.points, options, logger);
  ASSERT_TRUE(r.status.empty()) << r.status;
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_FALSE(r.rows[0].estimated);
  EXPECT_DOUBLE_EQ(r.rows[0].offset_m, 0.0);
  EXPECT_EQ(r.weeds, scene.weeds.size());
  EXPECT_EQ(r.spray.events.size(), 2u * scene.weeds.size());
}

TEST(PlantPipeline, NoPointsNaNsAndNoGround) {
  core::MemoryLogger logger;
  const PlantOptions options;
  PlantResult r = DetectPlants({}, options, logger);
  EXPECT_NE(r.status.find("no points"), std::string::npos) << r.status;
  // A vertical wall of points with NaNs among them: no level plane.
  std::vector<Eigen::Vector3f> wall;
  for (double y = 0; y < 1.0; y += 0.01)
    for (double z = 0; z < 1.0; z += 0.01) wall.emplace_back(0.0f, float(y), float(z));
  wall.emplace_back(NAN, 0.0f, 0.0f);
  r = DetectPlants(wall, options, logger);
  EXPECT_NE(r.status.find("no ground plane"), std::string::npos) << r.status;
  EXPECT_FALSE(r.has_ground);
  EXPECT_TRUE(r.plants.empty());
  EXPECT_EQ(r.input_points, wall.size() - 1);
  const std::string dir = test::MakeTempDir("plant_pipeline_no_ground");
  WritePlantOutputs(dir, r, options, terrain::LocalCrs("test"));
  std::ifstream csv(fs::path(dir) / "plants.csv");
  std::string first;
  std::getline(csv, first);
  EXPECT_NE(first.find("no ground plane"), std::string::npos) << first;
  std::ifstream json(fs::path(dir) / "plant_summary.json");
  const std::string text((std::istreambuf_iterator<char>(json)), {});
  EXPECT_NE(text.find("no ground plane"), std::string::npos);
}

TEST(PlantPipeline, OneClusterOfEverythingAndNoPlants) {
  core::MemoryLogger logger;
  const PlantOptions options;
  // A 1 m table top 0.3 m above a larger floor: one cluster far wider than a plant.
  std::vector<Eigen::Vector3f> table;
  for (double x = -1.0; x <= 1.0; x += 0.01) {
    for (double y = -1.0; y <= 1.0; y += 0.01) {
      const bool top = std::abs(x) < 0.5 && std::abs(y) < 0.5;
      table.emplace_back(float(x), float(y), top ? 0.3f : 0.0f);
    }
  }
  PlantResult r = DetectPlants(table, options, logger);
  EXPECT_NE(r.status.find("single cluster of everything"), std::string::npos) << r.status;
  EXPECT_EQ(r.wide_clusters, 1u);
  EXPECT_TRUE(r.plants.empty());
  // Bare soil: a ground, nothing on it.
  std::vector<Eigen::Vector3f> soil;
  for (const auto& p : table) soil.emplace_back(p.x(), p.y(), 0.0f);
  r = DetectPlants(soil, options, logger);
  EXPECT_NE(r.status.find("no plants"), std::string::npos) << r.status;
  EXPECT_TRUE(r.has_ground);
  EXPECT_TRUE(std::isnan(r.spray.liquid_saving_percent) || r.rows.empty());
}

// Heights above the ground as the pipeline passes them to the split: points above its 4.5 cm
// band only.
struct HeightCloud {
  std::vector<Eigen::Vector2d> xy;
  std::vector<double> h;
  void Add(double x, double y, double z) {
    if (z <= 0.045) return;
    xy.emplace_back(x, y);
    h.push_back(z);
  }
};

TEST(PlantSplit, TwoTouchingDomesSplitNoisyTopsDoNot) {
  // Heights above the ground, as the pipeline passes them (points above its 4.5 cm band only).
  // Two cones 0.2 and 0.12 m high whose flanks meet at 0.06 m split in two; one cone with the
  // sonar's raw 3 mm noise, and a flat 6 cm weed top with 1 mm (a voxel centroid's) noise, do
  // not.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  HeightCloud two, cone, weed;
  for (double x = -0.1; x <= 0.2; x += 0.005) {
    for (double y = -0.1; y <= 0.1; y += 0.005) {
      const double a = 0.2 * std::max(0.0, 1.0 - std::hypot(x, y) / 0.07);
      const double b = 0.12 * std::max(0.0, 1.0 - std::hypot(x - 0.12, y) / 0.07);
      two.Add(x, y, std::max(a, b));
      cone.Add(x, y, a + 0.003 * noise(rng));
      weed.Add(x, y, std::hypot(x, y) < 0.05 ? 0.06 + 0.001 * noise(rng) : 0.0);
    }
  }
  const auto groups = SplitByPeaks(two.xy, two.h, 0.02, 0.02, 0.1);
  ASSERT_EQ(groups.size(), 2u);
  for (int i : groups[1]) EXPECT_GT(two.xy[static_cast<std::size_t>(i)].x(), 0.05);
  EXPECT_EQ(SplitByPeaks(cone.xy, cone.h, 0.02, 0.02, 0.1).size(), 1u);
  EXPECT_EQ(SplitByPeaks(weed.xy, weed.h, 0.02, 0.02, 0.1).size(), 1u);
  EXPECT_EQ(SplitByPeaks(two.xy, two.h, 0.02, 0.0, 0.1).size(), 1u);  // off
}

TEST(PlantSplit, AJumpSeparatesALowWeedUnderATallCropsSide) {
  // Heights above the ground (points above the 4.5 cm band), 5 mm apart, 1 mm noise. A thin crop
  // as the sonar's cone shows it (an 18 cm top 3 cm in radius, falling straight down) beside a
  // flat 8 cm weed 6 cm in radius whose canopy reaches under it: the weed's top is no peak (the
  // flooding reaches it from the crop's side), the jump of 10 cm cuts it off. The crop alone,
  // the weed alone and a steep cone (5.7 cm drop per 2 cm cell, each ring a terrace one cell
  // wide) stay whole.
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.001);
  HeightCloud both, crop, weed, cone;
  for (double x = -0.1; x <= 0.2; x += 0.005) {
    for (double y = -0.1; y <= 0.1; y += 0.005) {
      const double c = std::hypot(x, y) < 0.03 ? 0.18 : 0.0;
      const double w = std::hypot(x - 0.08, y) < 0.06 ? 0.08 : 0.0;
      both.Add(x, y, std::max(c, w) + noise(rng));
      crop.Add(x, y, c + noise(rng));
      weed.Add(x, y, w + noise(rng));
      cone.Add(x, y, 0.2 * std::max(0.0, 1.0 - std::hypot(x, y) / 0.07) + 0.003 * noise(rng));
    }
  }
  ASSERT_EQ(SplitByPeaks(both.xy, both.h, 0.02, 0.02, 0.1).size(), 1u);
  const auto groups = SplitAtJumps(both.xy, both.h, 0.02, 0.04);
  ASSERT_EQ(groups.size(), 2u);
  // The crop's cells first (with the weed's points under its top), then the weed's.
  for (int i : groups[1]) EXPECT_LT(both.h[static_cast<std::size_t>(i)], 0.1);
  EXPECT_GT(groups[1].size(), 2 * groups[0].size());
  EXPECT_EQ(SplitAtJumps(crop.xy, crop.h, 0.02, 0.04).size(), 1u);
  EXPECT_EQ(SplitAtJumps(weed.xy, weed.h, 0.02, 0.04).size(), 1u);
  EXPECT_EQ(SplitAtJumps(cone.xy, cone.h, 0.02, 0.04).size(), 1u);
  EXPECT_EQ(SplitAtJumps(both.xy, both.h, 0.02, 0.0).size(), 1u);  // off
}

TEST(PlantSonar, CarvingRemovesCapSamplesInsideAnotherReadingsFreeSpace) {
  // Two readings looking down from 1 m, 5 cm apart: A sees the floor at 1.0 m, B an echo at
  // 0.6 m. B's cap samples inside A's cone at < 1.0 m contradict A and are carved; B's samples
  // outside A's cone stay.
  core::MemoryLogger logger;
  const core::SE3 down(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())),
                       Eigen::Vector3d::Zero());
  std::vector<SonarReadingPose> readings(2);
  for (int k = 0; k < 2; ++k) {
    readings[k].reading.cone_rad = 15.0 * M_PI / 180.0;
    readings[k].reading.valid = true;
    readings[k].T_world_sonar = down;
    readings[k].T_world_sonar.translation = Eigen::Vector3d(0.05 * k, 0.0, 1.0);
  }
  readings[0].reading.range_m = 1.0;
  readings[1].reading.range_m = 0.6;
  PlantSonarOptions options;
  const SonarCloud carved = SonarConePoints(readings, options, logger);
  EXPECT_TRUE(carved.carving);
  EXPECT_EQ(carved.valid, 2u);
  EXPECT_GT(carved.carved, 0u);
  const double tan_half = std::tan(7.5 * M_PI / 180.0);
  for (const Eigen::Vector3d& p : carved.points) {
    if (p.z() > 0.1) {  // B's samples: outside A's cone (horizontal offset > depth * tan)
      EXPECT_GT(std::hypot(p.x(), p.y()), (1.0 - p.z()) * tan_half - 1e-9) << p.transpose();
    }
  }
  options.carve = false;
  const SonarCloud kept = SonarConePoints(readings, options, logger);
  EXPECT_EQ(kept.carved, 0u);
  EXPECT_EQ(kept.points.size(), kept.samples);
  EXPECT_EQ(kept.samples, 2u * (1 + 6 + 12 + 18));
}

}  // namespace
}  // namespace fieldslam::mappers::vegetation
