// The tree stage end to end, as a user runs it: a simulated under-canopy forest flight
// (configs/sim_forest.yaml, from the flight cache) through `fieldslam run --config
// configs/forest_vegetation.yaml` (LiDAR-inertial, the estimator's own poses, the vegetation
// mapper: keyframe returns within 20 m at 2 cm, placed with the final poses, the terrain
// layer's ground, then the tree stage), its trees.csv scored against ground_truth/trees.csv
// with the run's world placed in the simulator's by the first poses:
//   - a true tree is observable when the mapper's cloud (vegetation_instances.ply) holds
//     >= kObservablePoints points on its
//     stem surface (within 0.1 m of the true radius) 1.0-2.5 m above its base (the stem slice)
//     spanning at least half the slice's height (0.75 m): a stem the flight did not see, or saw
//     with one or two far LiDAR rings only, cannot be told from a branch or a bush;
//   - detections and true trees are paired one to one, nearest first, within 0.5 m; recall =
//     paired observable trees / observable trees, precision = paired detections / detections
//     (a detection paired with a non-observable tree is a true tree, not a false one);
//   - stem position RMSE over the paired observable trees <= 0.10 m;
//   - DBH RMSE over the paired trees whose stem has >= 50 map points in the breast-height band
//     (1.3 +- 0.25 m, the fit's band) <= 0.02 m (the bound), and >= 90 % of those have
//     a DBH.
// Seeds 1, 3, 5, 7 (FIELDSLAM_VEGETATION_SEEDS flies others). Seeds 1-6 were looked at while
// tuning (1-3 the stages, 1 and 5 the DBH standard-error gate, 1-6 the per-keyframe offsets of
// the along-ray refit, dbh.keyframe_sigma_m); 7 (and 8) were flown only after that was fixed:
// 7 is the held-out seed here (docs/VEGETATION.md).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/trajectory_io.hpp"
#include "sim/sim_options.hpp"
#include "test/support/flight_cache.hpp"

namespace fieldslam {
namespace {

namespace fs = std::filesystem;

constexpr double kFlightSeconds = 5.0;
constexpr int kObservablePoints = 30;
constexpr int kDbhPoints = 50;

std::string Flight(int seed) {
  return test::CachedFlight("sim_forest.yaml", [seed](sim::SimOptions& o) {
    o.seed = static_cast<std::uint64_t>(seed);
    o.duration_s = kFlightSeconds;
    o.camera.enabled = false;
  });
}

std::vector<int> Seeds() {
  const char* env = std::getenv("FIELDSLAM_VEGETATION_SEEDS");
  if (env == nullptr) return {1, 3, 5, 7};
  std::vector<int> seeds;
  std::istringstream in(env);
  for (std::string s; std::getline(in, s, ',');) seeds.push_back(std::stoi(s));
  return seeds;
}

TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  for (int seed : Seeds()) EXPECT_FALSE(Flight(seed).empty());
}

int RunCommand(const std::string& command, const fs::path& log) {
  return std::system((command + " > " + log.string() + " 2>&1").c_str());
}

Eigen::Isometry3d FirstTumPose(const fs::path& tum) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix().topRows<3>() = io::ReadTum(tum.string()).poses.at(0);
  return T;
}

/// Rows of a CSV with a header, as numbers (empty fields NaN).
std::vector<std::vector<double>> ReadCsv(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream s(line);
    for (std::string f; std::getline(s, f, ',');) row.push_back(f.empty() ? NAN : std::stod(f));
    if (line.back() == ',') row.push_back(NAN);
    rows.push_back(row);
  }
  return rows;
}

/// x y z of vegetation_instances.ply (doubles, then 4 uchar and an int per vertex).
std::vector<Eigen::Vector3d> ReadInstancePly(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line) && line != "end_header")
    if (line.rfind("element vertex ", 0) == 0) n = std::stoul(line.substr(15));
  std::vector<Eigen::Vector3d> points(n);
  char record[32];
  for (std::size_t i = 0; i < n && in.read(record, sizeof(record)); ++i)
    std::memcpy(points[i].data(), record, 24);
  return points;
}

struct TrueTree {
  Eigen::Vector2d xy;
  double z_base = 0, dbh = 0;
  int slice_points = 0, band_points = 0;
  double h_lo = 1e9, h_hi = -1e9;  // height span of the stem points in the slice
  bool Observable() const { return slice_points >= kObservablePoints && h_hi - h_lo >= 0.75; }
};

struct Score {
  int observable = 0, found = 0, detections = 0, true_detections = 0;
  double stem_rmse_m = 0, dbh_rmse_m = 0, dbh_max_m = 0;
  int dbh_eligible = 0, dbh_fitted = 0;
};

/// Counts the run's map points on each true stem (in the simulator's frame).
void CountStemPoints(const std::vector<Eigen::Vector3d>& map, std::vector<TrueTree>& trees) {
  for (const Eigen::Vector3d& p : map)
    for (TrueTree& t : trees) {
      const double d = (p.head<2>() - t.xy).norm();
      if (std::abs(d - 0.5 * t.dbh) > 0.1) continue;
      const double h = p.z() - t.z_base;
      if (h >= 1.0 && h <= 2.5) {
        ++t.slice_points;
        t.h_lo = std::min(t.h_lo, h);
        t.h_hi = std::max(t.h_hi, h);
      }
      if (std::abs(h - 1.3) <= 0.25) ++t.band_points;
    }
}

Score ScoreSeed(int seed) {
  const std::string src = FIELDSLAM_SOURCE_DIR, bin = FIELDSLAM_BIN;
  const fs::path data = Flight(seed);
  const fs::path work =
      fs::temp_directory_path() /
      ("fieldslam_vegetation_" + std::to_string(seed) + "_" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const std::string config = src + "/configs/forest_vegetation.yaml";
  EXPECT_EQ(RunCommand(bin + " --quiet run --config " + config + " --dataset " + data.string() +
                           " --out " + (work / "run").string(),
                       work / "run.log"),
            0)
      << std::ifstream(work / "run.log").rdbuf();
  const Eigen::Isometry3d T_gt_est =
      FirstTumPose(data / "groundtruth.tum") * FirstTumPose(work / "run/trajectory.tum").inverse();
  std::vector<TrueTree> truth;
  for (const auto& r : ReadCsv(data / "ground_truth/trees.csv"))
    truth.push_back({Eigen::Vector2d(r[1], r[2]), r[3], r[4]});
  std::vector<Eigen::Vector3d> map = ReadInstancePly(work / "run/vegetation_instances.ply");
  for (Eigen::Vector3d& p : map) p = T_gt_est * p;
  CountStemPoints(map, truth);
  struct Detection {
    Eigen::Vector2d xy;
    double dbh;
    std::vector<double> row;
  };
  std::vector<Detection> found;
  for (const auto& r : ReadCsv(work / "run/trees.csv"))
    found.push_back({(T_gt_est * Eigen::Vector3d(r[1], r[2], r[3])).head<2>(), r[4], r});
  // One-to-one pairs, nearest first, within 0.5 m.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < truth.size(); ++i)
    for (std::size_t j = 0; j < found.size(); ++j) {
      const double d = (truth[i].xy - found[j].xy).norm();
      if (d < 0.5) pairs.emplace_back(d, i, j);
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> of_truth(truth.size(), -1), of_found(found.size(), -1);
  for (const auto& [d, i, j] : pairs)
    if (of_truth[i] < 0 && of_found[j] < 0) {
      of_truth[i] = static_cast<int>(j);
      of_found[j] = static_cast<int>(i);
    }
  Score s;
  s.detections = static_cast<int>(found.size());
  for (const int i : of_found) s.true_detections += i >= 0;
  double sum2 = 0, dbh2 = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const TrueTree& t = truth[i];
    if (!t.Observable()) continue;
    ++s.observable;
    if (of_truth[i] < 0) {
      std::cout << "seed " << seed << ": missed tree " << i << " at " << t.xy.transpose() << " ("
                << t.slice_points << " stem points)\n";
      continue;
    }
    ++s.found;
    const Detection& d = found[static_cast<std::size_t>(of_truth[i])];
    sum2 += (d.xy - t.xy).squaredNorm();
    if (t.band_points < kDbhPoints) continue;
    ++s.dbh_eligible;
    if (!std::isfinite(d.dbh)) continue;
    ++s.dbh_fitted;
    if (std::getenv("FIELDSLAM_VEGETATION_VERBOSE") != nullptr)
      std::cout << "seed " << seed << " tree " << i << " at " << t.xy.transpose() << ": dbh "
                << t.dbh << " est " << d.dbh << " err " << d.dbh - t.dbh << " band "
                << t.band_points << " fit_pts " << d.row[11] << " rmse " << d.row[12] << " arc "
                << d.row[13] << " pos_err " << (d.xy - t.xy).norm() << "\n";
    dbh2 += (d.dbh - t.dbh) * (d.dbh - t.dbh);
    s.dbh_max_m = std::max(s.dbh_max_m, std::abs(d.dbh - t.dbh));
  }
  s.stem_rmse_m = s.found > 0 ? std::sqrt(sum2 / s.found) : NAN;
  s.dbh_rmse_m = s.dbh_fitted > 0 ? std::sqrt(dbh2 / s.dbh_fitted) : NAN;
  std::cout << "seed " << seed << ": " << s.observable << " observable trees, " << s.found
            << " found; " << s.detections << " detections, " << s.true_detections
            << " true; stem RMSE " << s.stem_rmse_m << " m; DBH RMSE " << s.dbh_rmse_m << " m (max "
            << s.dbh_max_m << " m) over " << s.dbh_fitted << " of " << s.dbh_eligible
            << " stems with >= " << kDbhPoints << " band points\n";
  if (std::getenv("FIELDSLAM_KEEP_VEGETATION_RUNS") == nullptr) fs::remove_all(work);
  return s;
}

class VegetationForest : public ::testing::TestWithParam<int> {};

TEST_P(VegetationForest, TreesFromTheEstimatedMap) {
  const Score s = ScoreSeed(GetParam());
  ASSERT_GE(s.observable, 10);
  EXPECT_GE(static_cast<double>(s.found) / s.observable, 0.95);
  ASSERT_GT(s.detections, 0);
  EXPECT_GE(static_cast<double>(s.true_detections) / s.detections, 0.95);
  EXPECT_LE(s.stem_rmse_m, 0.10);
  ASSERT_GE(s.dbh_eligible, 5);
  EXPECT_GE(static_cast<double>(s.dbh_fitted) / s.dbh_eligible, 0.9);
  // Measured 0.009-0.014 m on seeds 1-8 (docs/VEGETATION.md).
  EXPECT_LE(s.dbh_rmse_m, 0.02);
}
INSTANTIATE_TEST_SUITE_P(Seeds, VegetationForest, ::testing::ValuesIn(Seeds()));

}  // namespace
}  // namespace fieldslam
