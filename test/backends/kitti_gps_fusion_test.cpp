// Real GNSS fusion: the real KITTI 00 GPS fixes (../shared/data/kitti00_gps, another frame and
// clock than the odometry) fused with the KITTI 00 ORB-SLAM trajectory of evo's test data used
// as relative-pose measurements, compared with the KITTI ground truth.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <fstream>
#include <optional>

#include "backends/estimator.hpp"
#include "eval/evaluate.hpp"
#include "frontends/builtin_frontends.hpp"
#include "frontends/gnss/geo_alignment.hpp"
#include "frontends/gnss/gnss_frontend.hpp"
#include "frontends/gnss/gnss_options.hpp"
#include "frontends/odometry/odometry_frontend.hpp"
#include "io/position_log.hpp"
#include "io/trajectory_io.hpp"
#include "test/support/data.hpp"

namespace fieldslam {
namespace {

struct Kitti00 {
  io::TrajectoryTable orb;
  io::TrajectoryTable gt;
  std::vector<core::Timestamp> stamps;
  std::vector<core::GnssFix> fixes;
};

Kitti00 Load() {
  Kitti00 k;
  k.orb = io::ReadKitti(test::SharedDataPath("evo_test/KITTI_00_ORB.txt"));
  k.gt = io::ReadKitti(test::SharedDataPath("kitti_gt/poses/00.txt"));
  std::ifstream times(test::SharedDataPath("evo_test/KITTI_00_gt_times.txt"));
  double t = 0.0;
  while (times >> t) k.stamps.push_back(static_cast<core::Timestamp>(std::llround(t * 1e9)));
  // SOURCE.md: t_odometry = Time - Time[0] + offset (offset unknown, about -0.6 s): re-base the
  // receiver clock at its first fix and let the GNSS frontend find the offset.
  k.fixes = io::ReadPositionLog(test::SharedDataPath("kitti00_gps/KittiGps_converted.txt"));
  const core::Timestamp t0 = k.fixes.front().stamp_ns;
  for (auto& f : k.fixes) f.stamp_ns -= t0;
  return k;
}

double ApeSe3(const io::TrajectoryTable& gt, const io::TrajectoryTable& est) {
  eval::EvalOptions o;
  o.association.by_index = true;
  o.alignment.mode = eval::AlignmentMode::kSE3;
  return eval::Evaluate(gt, est, o).stats.rmse;
}

/// The ground truth's point `lever` (body frame) at time t (s), interpolated; nullopt outside.
std::optional<Eigen::Vector3d> GroundTruthAt(
    const Kitti00& k, double t, const Eigen::Vector3d& lever = Eigen::Vector3d::Zero()) {
  auto hi = std::lower_bound(k.stamps.begin(), k.stamps.end(),
                             static_cast<core::Timestamp>(std::llround(t * 1e9)));
  if (hi == k.stamps.begin() || hi == k.stamps.end()) return std::nullopt;
  const std::size_t j = static_cast<std::size_t>(hi - k.stamps.begin());
  const double s = (t * 1e9 - static_cast<double>(k.stamps[j - 1])) /
                   static_cast<double>(k.stamps[j] - k.stamps[j - 1]);
  const Eigen::Matrix3d R = k.gt.poses[j - 1].leftCols<3>();
  return Eigen::Vector3d((1.0 - s) * k.gt.position(j - 1) + s * k.gt.position(j) + R * lever);
}

/// GPS alone: its best rigid alignment and clock offset against the ground truth.
double GpsAloneRmse(const Kitti00& k) {
  double best = 1e9;
  for (double offset = -1.5; offset <= 1.5; offset += 0.02) {
    std::vector<Eigen::Vector3d> world, geo;
    for (const auto& f : k.fixes) {
      const auto p = GroundTruthAt(k, static_cast<double>(f.stamp_ns) * 1e-9 + offset);
      if (!p) continue;
      world.push_back(*p);
      geo.push_back(f.local_position_m);
    }
    const auto fit = frontends::gnss::FitAlignment(geo, world, false);
    if (fit.valid) best = std::min(best, fit.rms_m);
  }
  return best;
}

struct Fused {
  core::Trajectory trajectory;
  std::optional<frontends::GeoAlignment> alignment;
};

/// `odometry` as relative-pose measurements plus the GPS fixes, with the configuration of
/// configs/kitti00_gps_odometry.yaml and `overrides`.
Fused Fuse(const Kitti00& k, const io::TrajectoryTable& odometry,
           const std::vector<core::ConfigOverride>& overrides = {}) {
  const std::string config =
      std::string(FIELDSLAM_TEST_SOURCE_DIR) + "/../configs/kitti00_gps_odometry.yaml";
  backends::EstimatorOptions eo =
      core::LoadConfigSection<backends::EstimatorOptions>(config, "estimator", overrides);
  backends::WindowOptions wo =
      core::LoadConfigSection<backends::WindowOptions>(config, "backend", overrides);
  frontends::FrontendSetup setup;
  setup.load_section = [&](const std::string& section, const core::VisitFn& visit) {
    core::LoadYamlSection(config, section, overrides, visit);
  };
  auto logger = std::make_shared<core::MemoryLogger>();
  backends::Estimator estimator(
      eo, wo, frontends::DefaultFrontendRegistry().CreateAll(eo.frontends, setup), logger);
  std::size_t g = 0;
  for (std::size_t i = 0; i < odometry.size(); ++i) {
    while (g < k.fixes.size() && k.fixes[g].stamp_ns <= k.stamps[i]) estimator.Feed(k.fixes[g++]);
    core::OdometryPose p;
    p.stamp_ns = k.stamps[i];
    p.index = static_cast<std::int64_t>(i);
    const Eigen::Matrix3d R = odometry.poses[i].leftCols<3>();
    p.t_odom_body = odometry.position(i);
    p.q_odom_body = Eigen::Quaterniond(R).normalized().coeffs();
    estimator.Feed(p);
  }
  while (g < k.fixes.size()) estimator.Feed(k.fixes[g++]);
  estimator.Finish();
  return {estimator.Trajectory(), estimator.geo_alignment()};
}

TEST(KittiGpsFusion, FusedApeBeatsOdometryAloneAndGpsAlone) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti00_gps/KittiGps_converted.txt");
  FIELDSLAM_REQUIRE_SHARED_DATA("evo_test/KITTI_00_ORB.txt");
  const Kitti00 k = Load();
  ASSERT_EQ(k.orb.size(), k.stamps.size());
  ASSERT_EQ(k.gt.size(), k.stamps.size());

  const Fused fused = Fuse(k, k.orb);
  ASSERT_EQ(fused.trajectory.size(), k.orb.size());
  const double ape_fused = ApeSe3(k.gt, io::FromTrajectory(fused.trajectory, "fused"));
  const double ape_orb = ApeSe3(k.gt, k.orb);
  const double gps_alone = GpsAloneRmse(k);
  ASSERT_TRUE(fused.alignment.has_value());
  std::printf(
      "KITTI 00: ORB odometry alone APE %.3f m, GPS alone %.3f m RMSE, fused APE %.3f m "
      "(goal <= 0.5 m); estimated clock offset %.3f s\n",
      ape_orb, gps_alone, ape_fused, fused.alignment->time_offset_s);
  EXPECT_NEAR(ape_orb, 1.30, 0.01);
  EXPECT_LT(gps_alone, 0.75);
  EXPECT_LT(ape_fused, ape_orb);
  EXPECT_LT(ape_fused, gps_alone);
  EXPECT_NEAR(fused.alignment->time_offset_s, -0.6, 0.3);
}

/// The converted GPS log is not in metres on the ground: a similarity fits it to the ground
/// truth's antenna positions far better than a rigid transform. With a metric odometry (the
/// ground truth itself as the odometry), gnss.estimate_scale recovers that scale.
TEST(KittiGpsFusion, TheGeoFrameScaleOfAProjectedLogIsRecoveredAgainstAMetricOdometry) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti00_gps/KittiGps_converted.txt");
  const Kitti00 k = Load();
  const Fused fused = Fuse(k, k.gt, {{"gnss.estimate_scale", "true"}});
  ASSERT_TRUE(fused.alignment.has_value());
  const frontends::GeoAlignment& a = *fused.alignment;
  ASSERT_TRUE(a.estimate_scale);

  // Closed form: the similarity from the ground truth's antenna positions at the fix times
  // (the estimated clock offset) to the fixes.
  const std::string config =
      std::string(FIELDSLAM_TEST_SOURCE_DIR) + "/../configs/kitti00_gps_odometry.yaml";
  const auto gnss_options = core::LoadConfigSection<frontends::gnss::GnssOptions>(config, "gnss");
  const Eigen::Vector3d lever(gnss_options.lever_arm_m[0], gnss_options.lever_arm_m[1],
                              gnss_options.lever_arm_m[2]);
  std::vector<Eigen::Vector3d> world, geo;
  for (const auto& f : k.fixes) {
    const auto p =
        GroundTruthAt(k, static_cast<double>(f.stamp_ns) * 1e-9 + a.time_offset_s, lever);
    if (!p) continue;
    world.push_back(*p);
    geo.push_back(f.local_position_m);
  }
  Eigen::Matrix3Xd src(3, world.size()), dst(3, geo.size());
  for (std::size_t i = 0; i < world.size(); ++i) {
    src.col(static_cast<Eigen::Index>(i)) = world[i];
    dst.col(static_cast<Eigen::Index>(i)) = geo[i];
  }
  const Eigen::Matrix4d sim = Eigen::umeyama(src, dst, true);
  const double closed_form = sim.block<3, 1>(0, 0).norm();
  const Eigen::Matrix4d rigid = Eigen::umeyama(src, dst, false);
  const auto rms = [&](const Eigen::Matrix4d& T) {
    return std::sqrt(((T.topLeftCorner<3, 3>() * src).colwise() + T.topRightCorner<3, 1>() - dst)
                         .colwise()
                         .squaredNorm()
                         .mean());
  };
  const double ape = ApeSe3(k.gt, io::FromTrajectory(fused.trajectory, "fused"));
  std::printf(
      "KITTI 00 GPS log vs ground truth: rigid fit %.3f m, similarity fit %.3f m at scale "
      "%.5f; estimated scale %.5f, fused APE %.3f m\n",
      rms(rigid), rms(sim), closed_form, a.scale, ape);
  EXPECT_LT(rms(sim), 0.5 * rms(rigid));
  EXPECT_LT(std::abs(closed_form - 1.0), 0.01);
  EXPECT_NEAR(a.scale, closed_form, 3e-4);
}

}  // namespace
}  // namespace fieldslam
