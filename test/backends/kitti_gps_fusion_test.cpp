// Real GNSS fusion: the real KITTI 00 GPS fixes (../shared/data/kitti00_gps, another frame and
// clock than the odometry) fused with the KITTI 00 ORB-SLAM trajectory of evo's test data used
// as relative-pose measurements, compared with the KITTI ground truth.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "backends/estimator.hpp"
#include "eval/evaluate.hpp"
#include "frontends/builtin_frontends.hpp"
#include "frontends/gnss/geo_alignment.hpp"
#include "frontends/gnss/gnss_frontend.hpp"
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

/// GPS alone: its best rigid alignment and clock offset against the ground truth.
double GpsAloneRmse(const Kitti00& k) {
  double best = 1e9;
  for (double offset = -1.5; offset <= 1.5; offset += 0.02) {
    std::vector<Eigen::Vector3d> world, geo;
    for (const auto& f : k.fixes) {
      const double t = static_cast<double>(f.stamp_ns) * 1e-9 + offset;
      auto hi = std::lower_bound(k.stamps.begin(), k.stamps.end(),
                                 static_cast<core::Timestamp>(std::llround(t * 1e9)));
      if (hi == k.stamps.begin() || hi == k.stamps.end()) continue;
      const std::size_t j = static_cast<std::size_t>(hi - k.stamps.begin());
      const double s = (t * 1e9 - static_cast<double>(k.stamps[j - 1])) /
                       static_cast<double>(k.stamps[j] - k.stamps[j - 1]);
      world.push_back((1.0 - s) * k.gt.position(j - 1) + s * k.gt.position(j));
      geo.push_back(f.local_position_m);
    }
    const auto fit = frontends::gnss::FitAlignment(geo, world, false);
    if (fit.valid) best = std::min(best, fit.rms_m);
  }
  return best;
}

TEST(KittiGpsFusion, FusedApeBeatsOdometryAloneAndGpsAlone) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti00_gps/KittiGps_converted.txt");
  FIELDSLAM_REQUIRE_SHARED_DATA("evo_test/KITTI_00_ORB.txt");
  const Kitti00 k = Load();
  ASSERT_EQ(k.orb.size(), k.stamps.size());
  ASSERT_EQ(k.gt.size(), k.stamps.size());

  // The configuration of configs/kitti00_gps_odometry.yaml.
  const std::string config =
      std::string(FIELDSLAM_TEST_SOURCE_DIR) + "/../configs/kitti00_gps_odometry.yaml";
  backends::EstimatorOptions eo =
      core::LoadConfigSection<backends::EstimatorOptions>(config, "estimator");
  backends::WindowOptions wo = core::LoadConfigSection<backends::WindowOptions>(config, "backend");
  frontends::FrontendSetup setup;
  setup.load_section = [&](const std::string& section, const core::VisitFn& visit) {
    core::LoadYamlSection(config, section, {}, visit);
  };
  auto logger = std::make_shared<core::MemoryLogger>();
  backends::Estimator estimator(
      eo, wo, frontends::DefaultFrontendRegistry().CreateAll(eo.frontends, setup), logger);
  std::size_t g = 0;
  for (std::size_t i = 0; i < k.orb.size(); ++i) {
    while (g < k.fixes.size() && k.fixes[g].stamp_ns <= k.stamps[i]) estimator.Feed(k.fixes[g++]);
    core::OdometryPose p;
    p.stamp_ns = k.stamps[i];
    p.index = static_cast<std::int64_t>(i);
    const Eigen::Matrix3d R = k.orb.poses[i].leftCols<3>();
    p.t_odom_body = k.orb.position(i);
    p.q_odom_body = Eigen::Quaterniond(R).normalized().coeffs();
    estimator.Feed(p);
  }
  while (g < k.fixes.size()) estimator.Feed(k.fixes[g++]);
  estimator.Finish();

  const core::Trajectory fused = estimator.Trajectory();
  ASSERT_EQ(fused.size(), k.orb.size());
  const double ape_fused = ApeSe3(k.gt, io::FromTrajectory(fused, "fused"));
  const double ape_orb = ApeSe3(k.gt, k.orb);
  const double gps_alone = GpsAloneRmse(k);
  const auto alignment = estimator.geo_alignment();
  ASSERT_TRUE(alignment.has_value());
  std::printf(
      "KITTI 00: ORB odometry alone APE %.3f m, GPS alone %.3f m RMSE, fused APE %.3f m "
      "(goal <= 0.5 m); estimated clock offset %.3f s\n",
      ape_orb, gps_alone, ape_fused, alignment->time_offset_s);
  EXPECT_NEAR(ape_orb, 1.30, 0.01);
  EXPECT_LT(gps_alone, 0.75);
  EXPECT_LT(ape_fused, ape_orb);
  EXPECT_LT(ape_fused, gps_alone);
  EXPECT_NEAR(alignment->time_offset_s, -0.6, 0.3);
}

}  // namespace
}  // namespace fieldslam
