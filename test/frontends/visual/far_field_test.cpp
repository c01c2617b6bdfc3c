// Far-field stereo: the frontend on configs/sim_far_field.yaml (KITTI's focal length, baseline
// and image size; a level platform at 20 m/s over nearly textureless water between wooded valley
// sides, so that most stereo points lie 20-150 m away), against the simulator's exact truth.
// Checks the scale (path length) and the per-frame motion over several worlds, and the matcher's
// disparities against the ray-cast depth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "eval/metrics.hpp"
#include "io/euroc_source.hpp"
#include "io/trajectory_io.hpp"
#include "sim/camera_model.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"
#include "test/frontends/visual/visual_test_support.hpp"
#include "test/support/flight_cache.hpp"

namespace fieldslam::frontends::visual {
namespace {

// World seeds of the flights. 1 and 2 (and 3, 4, not kept for time) were looked at while
// choosing configs/stereo_far_field.yaml; 5 was not (held out).
constexpr int kSeeds[] = {1, 2, 5};

/// configs/sim_far_field.yaml for 2 s (21 frames, ~23 m), without the still start, camera only,
/// 2 x 2 rays per pixel (one ray renders every silhouette on whole pixels, separately in each
/// image: 1.2-2.2 cm per-frame errors that a sensor integrating over its pixels does not have).
/// Rendering the KITTI-sized pairs is most of this file's time.
void Shorten(sim::SimOptions& o) {
  o.duration_s = 2.0;
  o.trajectory.still_start_s = 0.0;
  o.imu.enabled = false;
  o.gnss.enabled = false;
  o.lidar.enabled = false;
  o.camera.write_labels = false;
  o.camera.supersampling = 2;
}

std::string Flight(int seed) {
  return fieldslam::test::CachedFlight("sim_far_field.yaml", [seed](sim::SimOptions& o) {
    Shorten(o);
    o.seed = seed;
  });
}

/// The `visual:` section of configs/stereo_far_field.yaml.
VisualOdometryOptions FarFieldOptions() {
  return core::LoadConfigSection<VisualOdometryOptions>(
      std::string(FIELDSLAM_TEST_SOURCE_DIR) + "/../configs/stereo_far_field.yaml", "visual");
}

// Only generates this file's flights into the flight cache: ctest runs it first (the
// <executable>_flights fixture, test/CMakeLists.txt), then the tests reading them.
TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  for (int seed : kSeeds) EXPECT_TRUE(std::filesystem::exists(Flight(seed) + "/groundtruth.tum"));
}

/// The true pose of the left camera at every result's stamp, relative to the first.
std::vector<io::Pose34> Truth(const std::string& dir,
                              const std::vector<VisualOdometryResult>& results) {
  const auto layout = io::FindEurocLayout(dir);
  const core::SE3 T_body_cam = io::ReadEurocCalibration(layout).BodySensor("cam0").value();
  const auto truth = io::ReadEuroc(layout.ground_truth_csv);
  std::vector<io::Pose34> reference;
  core::SE3 T_world_cam_first;
  std::size_t j = 0;
  for (const auto& r : results) {
    while (j + 1 < truth.size() && truth.stamps_ns[j + 1] <= r.stamp_ns) ++j;
    EXPECT_LE(std::abs(truth.stamps_ns[j] - r.stamp_ns), 1'000'000) << "no truth at the frame";
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topRows<3>() = truth.poses[j];
    const core::SE3 T_world_cam = core::SE3::FromMatrix(T) * T_body_cam;
    if (reference.empty()) T_world_cam_first = T_world_cam;
    reference.push_back((T_world_cam_first.Inverse() * T_world_cam).Matrix3x4());
  }
  return reference;
}

double PathLength(const std::vector<io::Pose34>& poses) {
  double length = 0.0;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    length += (poses[i].col(3) - poses[i - 1].col(3)).norm();
  }
  return length;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

TEST(FarField, PathLengthAndPerFrameMotionMatchTheTruth) {
  for (int seed : kSeeds) {
    const std::string dir = Flight(seed);
    const auto sequence = test::LoadEuroc(dir);
    ASSERT_GE(sequence.frames.size(), 20u) << dir;
    const auto results = test::Run(sequence, FarFieldOptions());
    const auto reference = Truth(dir, results);
    const auto estimate = test::Poses(results);
    // The scale (path length) and the per-frame motion; no APE: over 23 m of a nearly straight
    // route an SE(3) alignment is poorly conditioned.
    eval::RpeOptions rpe;
    const auto pairs = eval::RpePairs(estimate, rpe);
    const auto trans = eval::ComputeStatistics(
        eval::RpeErrors(reference, estimate, pairs, eval::PoseRelation::kTranslation));
    const auto rot = eval::ComputeStatistics(
        eval::RpeErrors(reference, estimate, pairs, eval::PoseRelation::kAngleDeg));
    int ok = 0;
    for (const auto& r : results) ok += r.status == TrackingStatus::kOk ? 1 : 0;
    const double ratio = PathLength(estimate) / PathLength(reference);
    std::printf(
        "far field seed %d, %zu frames (%.1f m): path length ratio %.4f, per-frame error median "
        "%.2f cm (max %.2f cm), rotation median %.4f deg, %d frames tracked\n",
        seed, results.size(), PathLength(reference), ratio, 100.0 * trans.median, 100.0 * trans.max,
        rot.median, ok);
    // The default options (configs/kitti_stereo.yaml's: 60 m depth cut, parabola, fusion
    // covariance from the measurement, 1000 features), for comparison only.
    const auto defaults = test::Run(sequence, VisualOdometryOptions{});
    const auto default_poses = test::Poses(defaults);
    const auto default_trans = eval::ComputeStatistics(
        eval::RpeErrors(reference, default_poses, eval::RpePairs(default_poses, rpe),
                        eval::PoseRelation::kTranslation));
    std::printf("  default options: path length ratio %.4f, per-frame error median %.2f cm\n",
                PathLength(default_poses) / PathLength(reference), 100.0 * default_trans.median);
    EXPECT_EQ(ok, static_cast<int>(results.size()) - 1) << "seed " << seed;
    EXPECT_NEAR(ratio, 1.0, 0.01) << "seed " << seed;
    EXPECT_LE(trans.median, 0.02) << "seed " << seed;
  }
}

// The matcher's disparities against the truth: the depth ray-cast through each stereo feature's
// left pixel in the simulated world. A subpixel bias shows at small disparity, where it is a
// large part of the disparity.
TEST(FarField, DisparityIsUnbiasedAtSmallDisparity) {
  const int seed = kSeeds[0];
  sim::SimOptions options = sim::LoadSimOptions(std::string(FIELDSLAM_TEST_SOURCE_DIR) +
                                                "/../configs/sim_far_field.yaml");
  Shorten(options);
  options.seed = seed;
  const sim::Flight flight = sim::PrepareFlight(options);
  const sim::CameraModel model(flight.options.camera);
  const core::SE3 T_body_cam =
      sim::PoseFromXyzRpyDeg(flight.options.camera.T_body_sensor, "camera");
  const auto sequence = test::LoadEuroc(Flight(seed));
  StereoOdometry odometry(sequence.calibration, FarFieldOptions());
  odometry.KeepStereoFeatures(true);
  const double fb = odometry.camera().fx * odometry.camera().baseline_m;
  std::vector<double> small, medium, large, all_d;
  for (std::size_t k = 0; k < sequence.frames.size(); k += 2) {
    const auto r = odometry.Track(sequence.frames[k]);
    const double t =
        1e-9 * static_cast<double>(sequence.frames[k].stamp_ns - flight.options.start_time_ns);
    const core::SE3 T_world_cam = flight.trajectory->Pose(t) * T_body_cam;
    // True disparity through pixel (u, v); NaN without a hit.
    const auto true_disparity = [&](double u, double v) {
      const Eigen::Vector3d ray = model.Ray(u, v);
      sim::Hit hit;
      if (!flight.scene->world->Raycast(T_world_cam.translation, T_world_cam.rotation * ray, 400.0,
                                        &hit)) {
        return std::numeric_limits<double>::quiet_NaN();
      }
      return fb / (hit.t * ray.z());
    };
    for (std::size_t i = 0; i < r.features.size(); ++i) {
      const Eigen::Vector2f& px = r.features.pixels[i];
      const double u = std::round(px.x()), v = std::round(px.y());
      // Only features away from depth edges: over the matcher's 11 x 11 patch the true
      // disparity is planar (each pair of opposite samples 5 px out averages to the centre's
      // within 0.05 px) and varies by less than 1 px.
      const double d_true = true_disparity(u, v);
      bool planar = !std::isnan(d_true);
      for (int k = 0; k < 4 && planar; ++k) {
        const int du = k == 0 ? 5 : k == 1 ? 0 : 5, dv = k == 0 ? 0 : k == 1 ? 5 : k == 2 ? 5 : -5;
        const double a = true_disparity(u + du, v + dv), b = true_disparity(u - du, v - dv);
        planar = !std::isnan(a) && !std::isnan(b) && std::abs(0.5 * (a + b) - d_true) < 0.05 &&
                 std::abs(a - b) < 1.0;
      }
      if (!planar) continue;
      const double d = px.x() - r.features.u_right[i];
      const double e = d - d_true;
      all_d.push_back(d_true);
      (d_true < 5.0 ? small : d_true < 10.0 ? medium : large).push_back(e);
    }
  }
  std::printf(
      "far field disparities: %zu features, median true disparity %.2f px; signed error "
      "median %.3f px below 5 px (%zu), %.3f px at 5-10 px (%zu), %.3f px above (%zu)\n",
      all_d.size(), Median(all_d), Median(small), small.size(), Median(medium), medium.size(),
      Median(large), large.size());
  EXPECT_LE(std::abs(Median(small)), 0.05);
  EXPECT_LE(std::abs(Median(medium)), 0.05);
}

}  // namespace
}  // namespace fieldslam::frontends::visual
