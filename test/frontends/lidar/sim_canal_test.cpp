// LidarOdometry alone on a short simulated canal flight, against the ground truth.
//
// The dataset (configs/sim_canal.yaml, camera off) is generated into the test's working
// directory and read back through io/ as `fieldslam run` reads it. Checks:
//   - the simulator and the reader agree: every return, placed in the world with the
//     ground-truth pose at its firing time (stamp + per-point time) and T_body_lidar, lies on
//     the world's surface;
//   - ICP alone, scan to scan from the true relative pose with true-motion deskew, stays near it;
//   - (DISABLED, not met yet) the per-frame LiDAR motion T_l(k-1)^-1 T_l(k) of the
//     odometry agrees with the ground truth's T_bl^-1 (T_b(k-1)^-1 T_b(k)) T_bl at the stamps.
//
// Why the canal is hard: a scan holds ~10k returns, 99 % on the two bank slopes within 4-9 m
// (the UAV flies below the bank tops; the 30 deg tilt sends the forward beams to the water,
// which returns nothing at that incidence, and the rear beams to the sky), so the canal axis is
// nearly unobservable (smallest 6x6 mode fraction 0.002-0.02). Solution remapping
// (lidar.registration.remap_fraction) keeps ICP's guess along those modes instead of letting
// it slide. What was measured on this flight: docs/experiments.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/se3.hpp"
#include "frontends/lidar/lidar_frontend.hpp"
#include "frontends/lidar/lidar_odometry.hpp"
#include "frontends/lidar/voxel_downsample.hpp"
#include "io/dataset.hpp"
#include "io/trajectory_io.hpp"
#include "sim/dataset.hpp"
#include "sim/scene.hpp"
#include "sim/sim_options.hpp"
#include "test/support/files.hpp"
#include "test/support/flight_cache.hpp"
#include "test/support/recording_context.hpp"

namespace fieldslam::frontends::lidar {
namespace {

namespace fs = std::filesystem;

constexpr double kFlightS = 20.0;

const std::string& Flight() {
  static const std::string dir = [] {
    sim::SimOptions o =
        sim::LoadSimOptions(std::string(FIELDSLAM_TEST_SOURCE_DIR) + "/../configs/sim_canal.yaml");
    o.duration_s = kFlightS;
    o.camera.enabled = false;
    o.output.write_point_labels = false;
    // From the flight cache: generated once per test run, shared by this file's test processes.
    return test::CachedFlight(o, "sim_canal_lidar");
  }();
  return dir;
}

// Only generates this file's flights into the flight cache: ctest runs it first (the
// <executable>_flights fixture, test/CMakeLists.txt), then the tests reading them.
TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  EXPECT_TRUE(std::filesystem::exists(Flight() + "/groundtruth.tum"));
}

/// Ground truth T_world_body by stamp (200 Hz), interpolated between rows.
class GroundTruth {
 public:
  explicit GroundTruth(const std::string& path) {
    const io::TrajectoryTable t = io::ReadTum(path);
    for (std::size_t i = 0; i < t.size(); ++i) {
      const Eigen::Matrix<double, 3, 4>& m = t.poses[i];
      poses_[t.stamps_ns[i]] = core::SE3(Eigen::Matrix3d(m.leftCols<3>()), m.col(3));
    }
  }
  core::SE3 At(core::Timestamp ns) const {
    auto hi = poses_.lower_bound(ns);
    if (hi == poses_.end()) return std::prev(hi)->second;
    if (hi->first == ns || hi == poses_.begin()) return hi->second;
    const auto lo = std::prev(hi);
    const double s =
        static_cast<double>(ns - lo->first) / static_cast<double>(hi->first - lo->first);
    return core::Interpolate(lo->second, hi->second, s);
  }

 private:
  std::map<core::Timestamp, core::SE3> poses_;
};

struct Flown {
  core::SE3 T_body_lidar;
  std::vector<std::shared_ptr<const core::LidarScan>> scans;
};

const Flown& Scans() {
  static const Flown flown = [] {
    Flown f;
    const io::DatasetInfo info = io::InspectDataset(Flight());
    f.T_body_lidar = info.calibration.BodySensor("lidar0").value();
    io::DatasetOptions o;
    o.imu = o.gnss = o.stereo = false;
    auto source = io::OpenDataset(Flight(), o);
    while (auto m = source->Next()) {
      if (auto* s = std::get_if<std::shared_ptr<const core::LidarScan>>(&*m)) f.scans.push_back(*s);
    }
    return f;
  }();
  return flown;
}

/// The simulator's options of the flight (as written to DIR/config.yaml).
sim::SimOptions Options() { return sim::LoadSimOptions(Flight() + "/config.yaml"); }

TEST(SimCanalLidar, ReturnsLandOnTheWorldSurface) {
  // Each return, placed in the world with the ground-truth pose at its firing time (stamp +
  // per-point time) and T_body_lidar from sensor.yaml, must be where the world's surface is:
  // a ray cast from the sensor origin towards it hits at its range (noise sigma 3 cm).
  const Flown& f = Scans();
  const GroundTruth gt(Flight() + "/groundtruth.tum");
  const sim::SimOptions o = Options();
  const core::LocalEnuFrame enu(
      core::Geodetic{o.origin.latitude_deg, o.origin.longitude_deg, o.origin.altitude_m});
  const sim::Scene scene = sim::BuildScene(o, enu);
  ASSERT_GT(f.scans.size(), 100u);
  double sum2 = 0.0, worst = 0.0;
  std::size_t n = 0, far = 0;
  for (std::size_t k = 0; k < f.scans.size(); k += 10) {
    const core::LidarScan& scan = *f.scans[k];
    ASSERT_TRUE(scan.has_point_time);
    for (std::size_t i = 0; i < scan.points.size(); i += 7) {
      const core::LidarPoint& p = scan.points[i];
      const core::SE3 T_world_lidar = gt.At(scan.stamp_ns + p.time_offset_ns) * f.T_body_lidar;
      const Eigen::Vector3d q = T_world_lidar * p.position.cast<double>();
      const Eigen::Vector3d d = q - T_world_lidar.translation;
      sim::Hit hit;
      if (!scene.world->Raycast(T_world_lidar.translation, d.normalized(), 200.0, &hit)) {
        ++far;
        continue;
      }
      const double e = hit.t - d.norm();
      sum2 += e * e;
      worst = std::max(worst, std::abs(e));
      if (std::abs(e) > 0.2) ++far;
      ++n;
    }
  }
  ASSERT_GT(n, 1000u);
  const double rms = std::sqrt(sum2 / static_cast<double>(n));
  std::printf("returns checked %zu: range rms %.3f m, worst %.3f m, off the surface %zu\n", n, rms,
              worst, far);
  EXPECT_LT(rms, 0.05);
  EXPECT_LT(static_cast<double>(far), 0.001 * static_cast<double>(n));
}

// Disabled: LiDAR-only odometry (no IMU, default options) on the canal is not bounded along it
// (metres per frame): the canal's axis is not observable from the LiDAR there, and the
// constant-velocity prediction the held direction keeps integrates what leaks into it
// (docs/LIDAR_CANAL.md). Kept as the target.
TEST(SimCanalLidar, DISABLED_OdometryFollowsTheGroundTruthFrameToFrame) {
  const Flown& f = Scans();
  const GroundTruth gt(Flight() + "/groundtruth.tum");
  LidarOdometry odometry{LidarOdometryOptions{}};
  std::vector<core::SE3> est, ref;
  std::size_t poor = 0, degenerate = 0;
  for (const auto& scan : f.scans) {
    const OdometryResult r = odometry.RegisterScan(*scan);
    if (r.status == ScanStatus::kSkipped) continue;
    if (r.status == ScanStatus::kPoorFit) ++poor;
    if (r.registration.degeneracy.degenerate) ++degenerate;
    est.push_back(r.T_map_scan);
    ref.push_back(gt.At(scan->stamp_ns) * f.T_body_lidar);
  }
  ASSERT_GT(est.size(), 100u);
  double worst_t = 0.0, worst_r = 0.0, sum_t = 0.0, sum_r = 0.0;
  std::size_t worst_k = 0;
  for (std::size_t k = 1; k < est.size(); ++k) {
    const core::SE3 de = est[k - 1].Inverse() * est[k];
    const core::SE3 dr = ref[k - 1].Inverse() * ref[k];
    const core::SE3 e = dr.Inverse() * de;
    const double et = e.translation.norm();
    const double er = core::AngleOf(e.rotation) * 180.0 / M_PI;
    sum_t += et;
    sum_r += er;
    if (et > worst_t) worst_k = k;
    worst_t = std::max(worst_t, et);
    worst_r = std::max(worst_r, er);
    if (k % 20 == 0 || et > 0.1) {
      const Eigen::Vector3d eb = f.T_body_lidar.rotation * e.translation;
      const Eigen::Vector3d rb = f.T_body_lidar.rotation * core::LogSO3(e.rotation) * 180.0 / M_PI;
      std::printf(
          "frame %3zu: est step %.3f m, gt step %.3f m, error %.3f m %.3f deg body t %.3f %.3f "
          "%.3f r %.2f %.2f %.2f\n",
          k, de.translation.norm(), dr.translation.norm(), et, er, eb.x(), eb.y(), eb.z(), rb.x(),
          rb.y(), rb.z());
    }
  }
  const double m = static_cast<double>(est.size() - 1);
  const core::SE3 total =
      (ref.front().Inverse() * ref.back()).Inverse() * (est.front().Inverse() * est.back());
  std::printf(
      "%zu frames: mean error %.4f m %.4f deg, worst %.4f m (frame %zu) %.4f deg; "
      "end-point error %.3f m over %.1f m; poor fits %zu, degenerate %zu\n",
      est.size(), sum_t / m, sum_r / m, worst_t, worst_k, worst_r, total.translation.norm(),
      (ref.front().Inverse() * ref.back()).translation.norm(), poor, degenerate);
  EXPECT_LT(sum_t / m, 0.02);
  EXPECT_LT(sum_r / m, 0.1);
  EXPECT_LT(worst_t, 0.1);
  EXPECT_LT(worst_r, 0.5);
}

/// The canal centreline of the flight (ground_truth/canal_profile.csv, every 1 m).
struct Centreline {
  std::vector<Eigen::Vector2d> xy;
  std::vector<double> heading;
  /// Index of the profile row nearest to a world position.
  std::size_t Nearest(const Eigen::Vector3d& p) const {
    std::size_t best = 0;
    for (std::size_t i = 1; i < xy.size(); ++i)
      if ((xy[i] - p.head<2>()).squaredNorm() < (xy[best] - p.head<2>()).squaredNorm()) best = i;
    return best;
  }
  /// Largest |heading change| per metre within +-half_m rows of i, rad/m.
  double Curvature(std::size_t i, std::size_t half_m) const {
    double worst = 0.0;
    const std::size_t lo = i > half_m ? i - half_m : 0;
    for (std::size_t j = std::max<std::size_t>(lo, 1); j <= std::min(i + half_m, xy.size() - 1);
         ++j)
      worst = std::max(worst, std::abs(std::remainder(heading[j] - heading[j - 1], 2.0 * M_PI)));
    return worst;
  }
};

Centreline ReadCentreline(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  Centreline c;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string f[4];
    for (auto& v : f) std::getline(row, v, ',');
    c.xy.emplace_back(std::stod(f[1]), std::stod(f[2]));
    c.heading.push_back(std::stod(f[3]));
  }
  return c;
}

TEST(SimCanalLidar, FlagsTheCanalAxisOnTheStraightStretch) {
  // LidarOdometry predicted with the true motion (as an ideal IMU would), on the scans where
  // the canal is straight (heading change below 1/250 rad/m within +-3 m): the frontend's
  // 6x6 analysis (the remapping's) must flag a mode there, and the translation along the
  // canal tangent must lie in the flagged modes (|cos| > 0.9 with their span) on at least 90 %
  // of them, and the weakest mode's translation be along it (mean |cos| > 0.95).
  const Flown& f = Scans();
  const GroundTruth gt(Flight() + "/groundtruth.tum");
  const Centreline line = ReadCentreline(Flight() + "/ground_truth/canal_profile.csv");
  ASSERT_GT(line.xy.size(), 100u);
  LidarOdometry odometry{LidarOdometryOptions{}};
  std::size_t straight = 0, flagged = 0, along = 0;
  double worst_cos = 1.0, weakest_sum = 0.0;
  std::optional<core::SE3> last;
  for (const auto& scan : f.scans) {
    const core::SE3 truth = gt.At(scan->stamp_ns) * f.T_body_lidar;
    const std::optional<core::SE3> prior =
        last ? std::optional<core::SE3>(last->Inverse() * truth) : std::nullopt;
    const OdometryResult r = odometry.RegisterScan(*scan, prior);
    last = truth;
    if (r.status == ScanStatus::kSkipped || r.status == ScanStatus::kFirst) continue;
    const std::size_t i = line.Nearest(truth.translation);
    if (line.Curvature(i, 3) > 1.0 / 250.0) continue;
    ++straight;
    const DegeneracyReport& d = r.registration.degeneracy;
    if (!d.degenerate_modes) continue;
    ++flagged;
    // The along-canal translation (scan frame, y = (rho, L phi) units) projected on the span
    // of the flagged modes: 1 when the LiDAR is blind along the canal.
    const Eigen::Vector3d tangent(std::cos(line.heading[i]), std::sin(line.heading[i]), 0.0);
    core::Vector6d y = core::Vector6d::Zero();
    y.head<3>() = truth.rotation.conjugate() * tangent;
    double in_span = 0.0;
    for (int m = 0; m < 6; ++m)
      if (!d.well_constrained[static_cast<std::size_t>(m)])
        in_span += std::pow(d.modes.directions.col(m).dot(y), 2);
    const double c = std::sqrt(in_span);
    worst_cos = std::min(worst_cos, c);
    if (c > 0.9) ++along;
    weakest_sum += std::abs((truth.rotation * d.WeakestTranslation()).dot(tangent));
  }
  std::printf(
      "straight stretch: %zu scans, %zu flagged degenerate, %zu with the canal axis in "
      "the flagged modes (worst |cos| %.3f; weakest mode's translation along it: mean "
      "|cos| %.3f)\n",
      straight, flagged, along, worst_cos,
      weakest_sum / static_cast<double>(std::max<std::size_t>(1, flagged)));
  ASSERT_GE(straight, 20u) << "the flight should cross a straight stretch";
  EXPECT_EQ(flagged, straight);
  // Measured 41 of 43 (the two others 0.68-0.8: the canal's width variation or a floating
  // object constrains part of the axis there, and ICP solved that part).
  EXPECT_GE(static_cast<double>(along), 0.9 * static_cast<double>(flagged));
  EXPECT_GT(weakest_sum / static_cast<double>(std::max<std::size_t>(1, flagged)), 0.95);
}

TEST(SimCanalLidar, ScanToScanFromTheTruthStaysNearIt) {
  // Registration alone, scan k against scan k-1, both deskewed with the true motion, from the
  // true relative pose: what ICP does with the canal's geometry when nothing else is wrong.
  const Flown& f = Scans();
  const GroundTruth gt(Flight() + "/groundtruth.tum");
  auto ref = [&](std::size_t k) { return gt.At(f.scans[k]->stamp_ns) * f.T_body_lidar; };
  auto twist = [&](std::size_t k) {
    return core::Vector6d(core::LogSE3(ref(k).Inverse() * ref(k + 1)) / 0.1);
  };
  const LidarOdometryOptions lo;
  const double rad = 1.0;
  double worst_t = 0.0, worst_r = 0.0;
  for (std::size_t k = 1; k + 1 < f.scans.size(); k += 15) {
    const auto a = Preprocess(*f.scans[k - 1], lo.preprocess, twist(k - 1));
    const auto b = Preprocess(*f.scans[k], lo.preprocess, twist(k));
    VoxelHashMap map(1.0, 30);
    map.AddPoints(VoxelDownsample(a.points, 0.3));
    const auto src = VoxelDownsample(VoxelDownsample(b.points, 0.3), 0.6);
    const core::SE3 truth = ref(k - 1).Inverse() * ref(k);
    const RegistrationOptions ro;
    RegistrationResult r = AlignPointsToMap(src, map, truth, IcpRadii{rad, rad / 3}, ro);
    ComputeInformation(src, map, IcpRadii{rad, rad / 3}, ro, &r);
    const core::SE3 e = truth.Inverse() * r.T_target_source;
    const Eigen::Vector3d eb = f.T_body_lidar.rotation * e.translation;
    const Eigen::Vector3d rb = f.T_body_lidar.rotation * core::LogSO3(e.rotation) * 180.0 / M_PI;
    worst_t = std::max(worst_t, e.translation.norm());
    worst_r = std::max(worst_r, rb.norm());
    std::printf(
        "scan %3zu, %zu points, %d iterations: error in body axes t %.3f %.3f %.3f m, "
        "r %.3f %.3f %.3f deg; smallest translation fraction %.4f\n",
        k, src.size(), r.iterations, eb.x(), eb.y(), eb.z(), rb.x(), rb.y(), rb.z(),
        r.degeneracy.translation_eigenvalues[0]);
  }
  std::printf("scan to scan from the truth: worst %.3f m, %.3f deg\n", worst_t, worst_r);
  // Without remap_fraction (plain Gauss-Newton) the slide along the canal reached 0.44 m.
  EXPECT_LT(worst_t, 0.15);
  EXPECT_LT(worst_r, 1.0);
}

/// Relative poses a LidarFrontend hands out on the flight with a perfect estimator (IMU
/// prediction, deskew and optimized windows from the ground truth): the error of their
/// along-canal translation (keyframes moving > 0.2 m along it), mean and RMS, m.
struct AlongCanalError {
  double mean_m = 0.0;
  double rms_m = 0.0;
  std::size_t relative = 0;
  double revisions = 0.0;
};

AlongCanalError RunWithAPerfectBackend(bool map_from_optimized) {
  const Flown& f = Scans();
  const GroundTruth gt(Flight() + "/groundtruth.tum");
  const Centreline line = ReadCentreline(Flight() + "/ground_truth/canal_profile.csv");
  // Fine voxels and no remapping: ICP measures the canal axis from the bushes (and is
  // biased along it by its own map when nothing corrects that map).
  LidarOdometryOptions lo;
  lo.map.voxel_size_m = 0.5;
  lo.source_voxel_m = 0.3;
  lo.registration.remap_fraction = 0.0;
  lo.deskew_model = "constant_velocity";
  LidarFrontendOptions fo;
  fo.map_from_optimized = map_from_optimized;
  LidarFrontend frontend(lo, fo, f.T_body_lidar, core::NullLogger());
  test::RecordingContext ctx;
  ctx.gravity_aligned = true;
  ctx.predict = [&](core::Timestamp t) {
    core::NavState s;
    s.stamp_ns = t;
    s.T_world_body = gt.At(t);
    return std::optional<core::NavState>(s);
  };
  std::vector<core::NavState> window;  // the last 10 keyframes, optimized = true
  std::optional<core::Timestamp> previous;
  for (const auto& scan : f.scans) {
    frontend.Consume(scan, ctx);
    frontend.OnKeyframe(previous, scan->stamp_ns, ctx);
    previous = scan->stamp_ns;
    window.push_back(*ctx.predict(scan->stamp_ns));
    if (window.size() > 10) window.erase(window.begin());
    frontend.OnOptimized(window, ctx);
  }
  frontend.Finish(ctx);
  AlongCanalError e;
  for (const auto& c : ctx.relative) {
    const core::SE3 a = gt.At(c.from_ns), b = gt.At(c.to_ns);
    const std::size_t i = line.Nearest(b.translation);
    const Eigen::Vector3d tangent(std::cos(line.heading[i]), std::sin(line.heading[i]), 0.0);
    if (std::abs((b.translation - a.translation).dot(tangent)) < 0.2) continue;
    const core::SE3 truth = a.Inverse() * b;
    const double along = (a.rotation * (c.T_from_to.translation - truth.translation)).dot(tangent);
    e.mean_m += along;
    e.rms_m += along * along;
    ++e.relative;
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, e.relative));
  e.mean_m /= n;
  e.rms_m = std::sqrt(e.rms_m / n);
  const auto d = frontend.Diagnostics();
  e.revisions = d.ValueOr("map_revisions", 0.0);
  std::printf(
      "map from the optimized poses %s: %zu moving relative poses, along-canal error "
      "mean %.3f m, RMS %.3f m; %.0f map revisions\n",
      map_from_optimized ? "on" : "off", e.relative, e.mean_m, e.rms_m, e.revisions);
  return e;
}

TEST(SimCanalLidar, TheMapFollowingAPerfectBackendMeasuresTheCanalAxisBetter) {
  // lidar_frontend.map_from_optimized re-places the local map with the window's poses. With a
  // perfect backend the map is then the true one, and the bushes measure the axis far better
  // than against the map built from the LiDAR's own poses (the test prints both). In the
  // estimator with the simulated IMU it does worse (docs/LIDAR.md): the option is off by default.
  const AlongCanalError own = RunWithAPerfectBackend(false);
  const AlongCanalError fed = RunWithAPerfectBackend(true);
  ASSERT_GT(fed.relative, 100u);
  EXPECT_EQ(own.revisions, 0.0);
  EXPECT_GT(fed.revisions, 100.0);
  EXPECT_LT(fed.rms_m, 0.15);
  EXPECT_LT(fed.rms_m, 0.6 * own.rms_m);
}

}  // namespace
}  // namespace fieldslam::frontends::lidar
