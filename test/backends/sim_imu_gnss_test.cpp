// Simulated flights: IMU + GNSS fusion against GNSS alone, and through a 30 s GNSS outage
// The flight is configs/sim_canal_small.yaml (a 270 m canal, there and back) with
// the simulator's default IMU and GNSS; LiDAR and camera are off.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <functional>

#include "backends/estimator.hpp"
#include "core/geodesy.hpp"
#include "eval/evaluate.hpp"
#include "frontends/builtin_frontends.hpp"
#include "io/dataset.hpp"
#include "io/trajectory_io.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"
#include "test/backends/run_support.hpp"

namespace fieldslam {
namespace {

namespace fs = std::filesystem;

struct Flight {
  std::string dir;
  sim::SimOptions options;
  io::TrajectoryTable gt;
};

const Flight& GetFlight() {
  static const Flight flight = [] {
    Flight f;
    const auto adjust = [](sim::SimOptions& o) {
      o.duration_s = 120.0;
      o.lidar.enabled = false;
      o.camera.enabled = false;
    };
    f.options = sim::LoadSimOptions(test::Configs() + "sim_canal_small.yaml");
    adjust(f.options);
    f.dir = test::GenerateFlight("sim_canal_small.yaml", "sim_imu_gnss_flight", adjust);
    f.gt = io::ReadTum(f.dir + "/groundtruth.tum");
    return f;
  }();
  return flight;
}

// Only generates this file's flights into the flight cache: ctest runs it first (the
// <executable>_flights fixture, test/CMakeLists.txt), then the tests reading them.
TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  EXPECT_TRUE(std::filesystem::exists(GetFlight().dir + "/groundtruth.tum"));
}

struct RunResult {
  core::Trajectory trajectory;
  std::vector<core::GnssFix> fixes;
  std::shared_ptr<core::MemoryLogger> log;
  std::size_t published = 0;        // PoseBus updates seen by a subscriber
  int max_revision = 0;             // highest revision among them
  double max_position_sigma = 0.0;  // largest published 1-sigma position, m
  std::size_t with_covariance = 0;  // updates with a covariance
};

/// Called after each real fix is fed; may feed more (bad) measurements.
using Injector = std::function<void(const core::GnssFix&, backends::Estimator&)>;

/// Runs imu + gnss over the flight; fixes with stamps in [outage_from, outage_to) are dropped.
RunResult RunFlight(const Flight& f, double outage_from_s, double outage_to_s,
                    const Injector& inject = {}) {
  backends::EstimatorOptions eo;
  eo.frontends = {"imu", "gnss"};
  backends::WindowOptions wo;
  frontends::FrontendSetup setup;
  setup.load_section = [](const std::string& section, const core::VisitFn& visit) {
    if (section == "gnss") {
      core::LoadYamlText("lever_arm_m: [0.0, 0.0, 0.15]", "test", {}, visit);
    }
  };
  auto log = std::make_shared<core::MemoryLogger>();
  backends::Estimator estimator(
      eo, wo, frontends::DefaultFrontendRegistry().CreateAll(eo.frontends, setup), log);
  io::DatasetOptions dataset;
  auto source = io::OpenDataset(f.dir, dataset);
  RunResult r;
  r.log = log;
  auto subscription = estimator.pose_bus().Subscribe();
  const core::Timestamp t0 = f.options.start_time_ns;
  while (auto m = source->Next()) {
    if (const auto* fix = std::get_if<core::GnssFix>(&*m)) {
      const double t = static_cast<double>(fix->stamp_ns - t0) * 1e-9;
      if (t >= outage_from_s && t < outage_to_s) continue;
      r.fixes.push_back(*fix);
    }
    estimator.Feed(*m);
    if (const auto* fix = std::get_if<core::GnssFix>(&*m); fix && inject) inject(*fix, estimator);
  }
  estimator.Finish();
  r.trajectory = estimator.Trajectory();
  for (const auto& p : subscription->Poll()) {
    ++r.published;
    r.max_revision = std::max(r.max_revision, p.revision);
    if (p.covariance.trace() > 0.0) {
      ++r.with_covariance;
      r.max_position_sigma = std::max(r.max_position_sigma,
                                      std::sqrt(p.covariance.topLeftCorner<3, 3>().trace() / 3.0));
    }
  }
  EXPECT_TRUE(subscription->Done());
  return r;
}

/// Per-pose translation errors after SE3 alignment, with their times since t0.
eval::EvalResult Ape(const Flight& f, const core::Trajectory& est) {
  eval::EvalOptions o;
  o.alignment.mode = eval::AlignmentMode::kSE3;
  o.association.max_diff_s = 0.01;
  return eval::Evaluate(f.gt, io::FromTrajectory(est, "estimate"), o);
}

/// GNSS alone: antenna fixes in the simulator's ENU against the true antenna position.
double GnssAloneRmse(const Flight& f, const std::vector<core::GnssFix>& fixes) {
  const core::LocalEnuFrame enu(
      {f.options.origin.latitude_deg, f.options.origin.longitude_deg, f.options.origin.altitude_m});
  const core::Trajectory gt = f.gt.ToTrajectory();
  double sse = 0.0;
  std::size_t n = 0;
  for (const auto& fix : fixes) {
    auto hi = std::lower_bound(
        gt.begin(), gt.end(), fix.stamp_ns,
        [](const core::StampedPose& p, core::Timestamp t) { return p.stamp_ns < t; });
    if (hi == gt.begin() || hi == gt.end()) continue;
    auto lo = std::prev(hi);
    const double s = static_cast<double>(fix.stamp_ns - lo->stamp_ns) /
                     static_cast<double>(hi->stamp_ns - lo->stamp_ns);
    const core::SE3 T = core::Interpolate(lo->T_world_body, hi->T_world_body, s);
    const Eigen::Vector3d antenna = T * Eigen::Vector3d(0.0, 0.0, 0.15);
    sse +=
        (enu.ToEnu({fix.latitude_deg, fix.longitude_deg, fix.altitude_m}) - antenna).squaredNorm();
    ++n;
  }
  return std::sqrt(sse / static_cast<double>(n));
}

TEST(SimImuGnss, FusionBeatsGnssAlone) {
  const Flight& f = GetFlight();
  const RunResult r = RunFlight(f, -1.0, -1.0);
  const eval::EvalResult ape = Ape(f, r.trajectory);
  const double gnss = GnssAloneRmse(f, r.fixes);
  std::printf("sim canal 120 s: IMU+GNSS APE %.3f m (%zu keyframes), GNSS alone %.3f m RMSE\n",
              ape.stats.rmse, r.trajectory.size(), gnss);
  EXPECT_LT(ape.stats.rmse, gnss);
}

TEST(SimImuGnss, StaysBoundedThroughA30sOutage) {
  const Flight& f = GetFlight();
  const double from = 50.0, to = 80.0;
  const RunResult r = RunFlight(f, from, to);
  const eval::EvalResult ape = Ape(f, r.trajectory);
  double before = 0.0, during = 0.0, after = 0.0;
  for (std::size_t i = 0; i < ape.errors.size(); ++i) {
    const double t = ape.error_times_s[i];
    double& bucket = t < from ? before : (t < to ? during : after);
    bucket = std::max(bucket, ape.errors[i]);
  }
  std::printf(
      "sim canal, GNSS outage %.0f-%.0f s: APE %.3f m; max error before %.3f m, during "
      "%.3f m, after %.3f m\n",
      from, to, ape.stats.rmse, before, during, after);
  EXPECT_LT(during, 5.0);
  EXPECT_LT(after, 2.0);
}

TEST(SimImuGnss, TwoRunsGiveIdenticalTrajectories) {
  const Flight& f = GetFlight();
  const RunResult a = RunFlight(f, -1.0, -1.0);
  const RunResult b = RunFlight(f, -1.0, -1.0);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    EXPECT_EQ(a.trajectory[i].stamp_ns, b.trajectory[i].stamp_ns);
    EXPECT_EQ(a.trajectory[i].T_world_body.translation, b.trajectory[i].T_world_body.translation);
    EXPECT_EQ(a.trajectory[i].T_world_body.rotation.coeffs(),
              b.trajectory[i].T_world_body.rotation.coeffs());
  }
  // The PoseBus: every keyframe reached the subscriber; corrections came as new revisions.
  EXPECT_GE(a.published, a.trajectory.size());
  EXPECT_GT(a.max_revision, 0);
  // Every keyframe carries its window marginal covariance, metres-level with 0.3 m GNSS.
  std::printf("PoseBus: %zu updates, %zu with covariance, largest position sigma %.3f m\n",
              a.published, a.with_covariance, a.max_position_sigma);
  EXPECT_EQ(a.with_covariance, a.published);
  EXPECT_GT(a.max_position_sigma, 0.01);
  EXPECT_LT(a.max_position_sigma, 10.0);
}

TEST(SimImuGnss, BadFixesAreRejectedWithAReasonAndTheRunGoesOn) {
  const Flight& f = GetFlight();
  int n = 0;
  const Injector inject = [&n](const core::GnssFix& fix, backends::Estimator& e) {
    ++n;
    core::GnssFix bad = fix;
    bad.stamp_ns += 1'000'000;  // 1 ms after the real fix
    if (n == 100) {
      bad.latitude_deg = std::nan("");
      e.Feed(bad);
    } else if (n == 150) {
      bad.horizontal_accuracy_m = 1e7;
      e.Feed(bad);
    } else if (n == 200) {
      bad.latitude_deg += 10000.0 / 6.371e6 * 180.0 / M_PI;  // 10 km north
      e.Feed(bad);
    } else if (n == 250) {
      bad.stamp_ns -= 2'000'000'000;  // 2 s in the past
      e.Feed(bad);
    }
  };
  const RunResult clean = RunFlight(f, -1.0, -1.0);
  const RunResult r = RunFlight(f, -1.0, -1.0, inject);
  std::string all;
  for (const auto& rec : r.log->records()) all += rec.message + "\n";
  EXPECT_NE(all.find("non-finite"), std::string::npos) << all;
  EXPECT_NE(all.find("accuracy"), std::string::npos) << all;
  EXPECT_NE(all.find("chi-square"), std::string::npos) << all;
  EXPECT_NE(all.find("older than the newest"), std::string::npos) << all;
  const double ape_clean = Ape(f, clean.trajectory).stats.rmse;
  const double ape = Ape(f, r.trajectory).stats.rmse;
  std::printf("with bad fixes: APE %.3f m (clean %.3f m)\n", ape, ape_clean);
  EXPECT_LT(ape, ape_clean * 1.2 + 0.02);
}

}  // namespace
}  // namespace fieldslam
