// LiDAR model: range noise, ring elevations, water absorption against known worlds.
#include "sim/lidar_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <set>

#include "sim/random.hpp"

namespace fieldslam::sim {
namespace {

std::shared_ptr<World> FlatWorld(std::uint8_t cls) {
  auto w = std::make_shared<World>(-125.0, -125.0, 0.5, 501, 501);
  for (int iy = 0; iy < w->ny(); ++iy) {
    for (int ix = 0; ix < w->nx(); ++ix) w->SetNode(ix, iy, 0.0f, cls);
  }
  w->Finalize();
  return w;
}

Trajectory Hover(double z) {
  Route r;
  r.points = {Eigen::Vector3d(0.0, 0.0, z)};
  TrajectoryTiming timing;
  timing.duration_s = 5.0;
  timing.knot_interval_s = 1.0;
  timing.ramp_s = 1.0;
  timing.gravity_mps2 = 9.81;
  return Trajectory(r, timing);
}

TEST(LidarModel, RangeNoiseHasTheConfiguredStd) {
  LidarOptions o;  // VLP-16 defaults, sigma 0.03 m
  const LidarModel model(o);
  const auto world = FlatWorld(kClassGround);
  const Trajectory traj = Hover(2.0);
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (int k = 0; k < 3; ++k) {
    const LidarSimScan scan =
        model.Simulate(*world, traj, core::SE3::Identity(), 0.1 * k, 0, StreamSeed(7, 300, k));
    for (const auto& p : scan.points) {
      const double e = p.position.cast<double>().norm() - p.true_range;
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  ASSERT_GT(n, 10000u);
  const double mean = sum / static_cast<double>(n),
               sd = std::sqrt(sum2 / static_cast<double>(n) - mean * mean);
  std::printf("range noise: %zu points, mean %.5f m, std %.5f m (config %.3f)\n", n, mean, sd,
              o.range_noise_m);
  EXPECT_NEAR(sd, o.range_noise_m, 0.1 * o.range_noise_m);
  EXPECT_NEAR(mean, 0.0, 0.002);
}

TEST(LidarModel, RingsHaveTheirElevationsAndPointTimesSpanTheSweep) {
  LidarOptions o;
  const LidarModel model(o);
  ASSERT_EQ(model.elevations().size(), 16u);
  for (int r = 0; r < 16; ++r) {
    EXPECT_NEAR(model.elevations()[r] * 180.0 / M_PI, -15.0 + 2.0 * r, 1e-9);
  }
  EXPECT_EQ(model.columns(), 1800);
  const auto world = FlatWorld(kClassGround);
  // Pitched 20 deg down, so that every ring sees the ground ahead.
  const core::SE3 pitched(
      Eigen::Quaterniond(Eigen::AngleAxisd(20.0 * M_PI / 180.0, Eigen::Vector3d::UnitY())),
      Eigen::Vector3d::Zero());
  std::set<int> rings;
  float t_min = 1, t_max = 0;
  for (const core::SE3& mount : {core::SE3::Identity(), pitched}) {
    const LidarSimScan scan = model.Simulate(*world, Hover(2.0), mount, 0.0, 0, 3);
    for (const auto& p : scan.points) {
      const double el = std::atan2(p.position.z(), p.position.head<2>().norm());
      EXPECT_NEAR(el, model.elevations()[p.ring], 2e-6);
      rings.insert(p.ring);
      t_min = std::min(t_min, p.time_s);
      t_max = std::max(t_max, p.time_s);
    }
  }
  EXPECT_EQ(rings.size(), 16u);
  EXPECT_LT(t_min, 0.001f);
  EXPECT_GT(t_max, 0.099f);
  EXPECT_LT(t_max, 0.1f);
}

TEST(LidarModel, WaterReturnsOnlyTheConfiguredFractionOfSteepHits) {
  LidarOptions o;
  o.water_return_fraction = 0.3;
  o.water_steep_angle_deg = 15.0;
  o.water_oblique_return_fraction = 0.0;
  const LidarModel model(o);
  const auto world = FlatWorld(kClassWater);
  // Spin axis horizontal: the sweep passes through nadir.
  const core::SE3 mount(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())),
                        Eigen::Vector3d::Zero());
  std::uint64_t steep = 0, steep_ret = 0, hits = 0, ret = 0;
  for (int k = 0; k < 10; ++k) {
    const LidarSimScan scan =
        model.Simulate(*world, Hover(3.0), mount, 0.1 * k, 0, StreamSeed(9, 300, k));
    steep += scan.steep_water_hits;
    steep_ret += scan.steep_water_returns;
    hits += scan.water_hits;
    ret += scan.water_returns;
    for (const auto& p : scan.points) {
      EXPECT_EQ(p.cls, kClassWater);
      // Only near-nadir returns: the point is within 15 deg of straight down (sensor +x).
      const double cos_nadir = p.position.x() / p.position.norm();
      EXPECT_GT(cos_nadir, std::cos(15.5 * M_PI / 180.0));
    }
  }
  const double rate = static_cast<double>(steep_ret) / static_cast<double>(steep);
  const double sigma = std::sqrt(0.3 * 0.7 / static_cast<double>(steep));
  std::printf(
      "water: %llu hits, %llu steep, steep return rate %.4f (config 0.3, 1 sigma %.4f), "
      "overall no-return rate %.4f\n",
      static_cast<unsigned long long>(hits), static_cast<unsigned long long>(steep), rate, sigma,
      1.0 - static_cast<double>(ret) / static_cast<double>(hits));
  ASSERT_GT(steep, 5000u);
  EXPECT_NEAR(rate, 0.3, 4 * sigma);
  EXPECT_EQ(ret, steep_ret);  // no oblique returns
}

TEST(LidarModel, PcdEncodingHasTheDocumentedLayout) {
  LidarSimPoint p;
  p.position = Eigen::Vector3f(1.0f, 2.0f, 3.0f);
  p.intensity = 4.0f;
  p.ring = 5;
  p.time_s = 0.25f;
  const std::string pcd = EncodePcdBinary({p, p});
  const auto data = pcd.find("DATA binary\n");
  ASSERT_NE(data, std::string::npos);
  EXPECT_NE(pcd.find("FIELDS x y z intensity ring t\nSIZE 4 4 4 4 2 4\nTYPE F F F F U F\n"),
            std::string::npos);
  EXPECT_NE(pcd.find("POINTS 2\n"), std::string::npos);
  EXPECT_EQ(pcd.size() - (data + 12), 44u);
  float t;
  std::memcpy(&t, pcd.data() + data + 12 + 22 + 18, 4);
  EXPECT_EQ(t, 0.25f);
}

}  // namespace
}  // namespace fieldslam::sim
