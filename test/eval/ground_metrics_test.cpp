// The terrain layer's ground score against the simulator's labels (eval/ground_metrics.hpp,
// eval/label_voxels.hpp) on a short simulated gantry scan of the crop field: the labeled returns
// themselves, placed with the true trajectory and classed by their labels, score 100 %; the same
// points with the classes swapped score 0 %; a dataset without labels is a kNotFound naming the
// folder.
#include "eval/ground_metrics.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "core/error.hpp"
#include "io/asl_streams.hpp"
#include "io/dataset.hpp"
#include "io/file_bytes.hpp"
#include "io/labeled_cloud_io.hpp"
#include "io/trajectory_io.hpp"
#include "sim/dataset.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::eval {
namespace {

namespace fs = std::filesystem;

TEST(GroundMetrics, LabeledReturnsScoreThemselves) {
  const std::string dir = test::MakeTempDir("ground_metrics");
  sim::SimOptions o;
  o.world = "field";
  o.duration_s = 1.0;
  o.lidar.azimuth_step_deg = 2.0;
  o.camera.enabled = false;
  sim::GenerateDataset(o, dir);

  // Every 5th return of the first scans at the true pose nearest its firing time (200 Hz rows:
  // within 1 cm at the flight's speed), classed by its label.
  const io::TrajectoryTable truth = io::ReadTum(dir + "/groundtruth.tum");
  const auto T_body_lidar = io::InspectDataset(dir).calibration.BodySensor("lidar0");
  ASSERT_TRUE(T_body_lidar);
  const std::set<std::uint32_t> ground_ids = {1, 3, 11};
  std::vector<Eigen::Vector3d> points;
  std::vector<std::uint8_t> classes, swapped;
  auto scans = io::OpenAslLidarStream(dir + "/mav0/lidar0/data.csv", dir + "/mav0/lidar0/data",
                                      core::NullLogger());
  for (int read = 0; scans->PeekStamp() && read < 4;) {
    const auto m = scans->Take();
    if (!m) continue;
    ++read;
    const auto& scan = *std::get<std::shared_ptr<const core::LidarScan>>(*m);
    const std::string bytes = io::ReadFileBytes(dir + "/ground_truth/lidar_labels/" +
                                                std::to_string(scan.stamp_ns) + ".label");
    ASSERT_EQ(bytes.size(), 4 * scan.points.size());
    for (std::size_t i = 0; i < scan.points.size(); i += 5) {
      const double t = core::ToSeconds(scan.stamp_ns + scan.points[i].time_offset_ns);
      std::size_t row = 0;
      while (row + 1 < truth.size() &&
             std::abs(truth.stamps_s[row + 1] - t) < std::abs(truth.stamps_s[row] - t))
        ++row;
      const core::SE3 T_world_body(
          Eigen::Quaterniond(Eigen::Matrix3d(truth.poses[row].leftCols<3>())),
          truth.poses[row].col(3));
      std::uint32_t label = 0;
      std::memcpy(&label, bytes.data() + 4 * i, 4);
      const core::LidarPoint& lp = scan.points[i];
      const Eigen::Vector3d p_lidar = lp.position.template cast<double>();
      points.push_back(T_world_body * (*T_body_lidar * p_lidar));
      classes.push_back(ground_ids.count(label) ? 2 : 1);
      swapped.push_back(ground_ids.count(label) ? 1 : 2);
    }
  }
  ASSERT_GT(points.size(), 500u);
  const std::vector<std::array<std::uint8_t, 3>> grey(points.size(), {128, 128, 128});
  io::WriteLabeledPly(dir + "/right.ply", points, classes, grey);
  io::WriteLabeledPly(dir + "/swapped.ply", points, swapped, grey);

  const GroundScore right = ScoreGroundClassification(dir + "/right.ply", dir, truth, Alignment{},
                                                      0.05, SimulatorGroundClasses());
  EXPECT_EQ(right.points, points.size());
  EXPECT_GT(right.scored, 0.99 * static_cast<double>(points.size()));
  EXPECT_GT(right.truth_ground, 0u);
  EXPECT_LT(right.truth_ground, right.scored);  // crops and weeds: both classes seen
  EXPECT_GT(right.accuracy, 0.99);
  const GroundScore wrong = ScoreGroundClassification(dir + "/swapped.ply", dir, truth, Alignment{},
                                                      0.05, SimulatorGroundClasses());
  EXPECT_LT(wrong.accuracy, 0.01);
  EXPECT_NEAR(wrong.ground_precision + right.ground_precision, 1.0, 0.02);

  fs::remove_all(dir + "/ground_truth/lidar_labels");
  const core::Error e = test::Catch([&] {
    ScoreGroundClassification(dir + "/right.ply", dir, truth, Alignment{}, 0.05,
                              SimulatorGroundClasses());
  });
  EXPECT_EQ(e.kind(), core::ErrorKind::kNotFound);
  EXPECT_NE(e.location().file.find("lidar_labels"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace fieldslam::eval
