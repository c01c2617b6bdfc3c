// Scan Context: rotation invariance and yaw on a real KITTI scan, near against far places,
// the database over a simulated forest flown twice, exclusion of recent keyframes, bad input.
#include "frontends/loop/scan_context.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/geodesy.hpp"
#include "core/units.hpp"
#include "io/kitti_bin_io.hpp"
#include "sim/lidar_model.hpp"
#include "sim/random.hpp"
#include "sim/scene.hpp"
#include "test/support/data.hpp"

namespace fieldslam::frontends::loop {
namespace {

constexpr double kSector = 2.0 * M_PI / 60.0;  // default sector angle

std::vector<Eigen::Vector3f> ReadScan(const std::string& relative) {
  const io::PointCloudReadResult r = io::ReadKittiBin(test::SharedDataPath(relative));
  std::vector<Eigen::Vector3f> points;
  points.reserve(r.scan.points.size());
  for (const auto& p : r.scan.points) points.push_back(p.position);
  return points;
}

// p_rotated = Rz(yaw) p.
std::vector<Eigen::Vector3f> Rotated(const std::vector<Eigen::Vector3f>& points, double yaw) {
  const Eigen::Matrix3f R =
      Eigen::AngleAxisf(static_cast<float>(yaw), Eigen::Vector3f::UnitZ()).toRotationMatrix();
  std::vector<Eigen::Vector3f> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(R * p);
  return out;
}

double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

TEST(ScanContextKitti, RotatedScanMatchesItselfAndGivesTheYaw) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti_scans/000000.bin");
  const std::vector<Eigen::Vector3f> scan = ReadScan("kitti_scans/000000.bin");
  ASSERT_GT(scan.size(), 100000u);
  const ScanContextOptions o;
  const ScanContext candidate = MakeScanContext(scan, o);
  EXPECT_GT(candidate.points_used, 100000u);
  // The query is the same place seen with the body turned by `yaw`: p_query = Rz(-yaw) p_cand,
  // so the yaw of T_candidate_query is +yaw. Whole sectors first, then arbitrary angles.
  for (double yaw_deg : {0.0, 30.0, -90.0, 174.0, 180.0, 17.0, -123.4, 75.5, 2.9, -178.0}) {
    const double yaw = core::DegToRad(yaw_deg);
    const ScanContext query = MakeScanContext(Rotated(scan, -yaw), o);
    const ScanContextMatch all = CompareScanContexts(query, candidate, -1);
    const ScanContextMatch fast = CompareScanContexts(query, candidate, o.shift_search_sectors);
    std::printf("yaw %7.1f deg: distance %.4f (sector-key window %.4f), yaw %7.1f deg\n", yaw_deg,
                all.distance, fast.distance, core::RadToDeg(all.yaw_rad));
    const bool whole = std::abs(std::remainder(yaw_deg, 6.0)) < 1e-9;
    EXPECT_LT(all.distance, whole ? 0.01 : 0.15) << yaw_deg;
    EXPECT_LE(std::abs(WrapAngle(all.yaw_rad - yaw)), (whole ? 0.01 : 1.0) * kSector) << yaw_deg;
    EXPECT_EQ(fast.shift, all.shift) << yaw_deg;
  }
}

TEST(ScanContextKitti, AnotherPlaceIsFartherThanANearbyScan) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti_scans/000005.bin");
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti_raw_excerpt/0000000000.bin");
  const ScanContextOptions o;
  const ScanContext s0 = MakeScanContext(ReadScan("kitti_scans/000000.bin"), o);
  // KITTI 00 frames 1 and 5: 0.7 m and 3.6 m further along the same street.
  const double d1 =
      CompareScanContexts(MakeScanContext(ReadScan("kitti_scans/000001.bin"), o), s0).distance;
  const double d5 =
      CompareScanContexts(MakeScanContext(ReadScan("kitti_scans/000005.bin"), o), s0).distance;
  // KITTI raw 2011_09_26: another drive, another town.
  double d_other = 1.0;
  for (const char* f : {"kitti_raw_excerpt/0000000000.bin", "kitti_raw_excerpt/0000000015.bin",
                        "kitti_raw_excerpt/0000000029.bin"}) {
    const double d = CompareScanContexts(MakeScanContext(ReadScan(f), o), s0).distance;
    std::printf("%s against kitti_scans/000000: %.4f\n", f, d);
    d_other = std::min(d_other, d);
  }
  std::printf("kitti_scans 000001: %.4f, 000005: %.4f, other drive (nearest): %.4f\n", d1, d5,
              d_other);
  EXPECT_LT(d1, d5 + 0.02);
  EXPECT_LT(d5, o.distance_threshold);
  EXPECT_GT(d_other, o.distance_threshold);
  EXPECT_GT(d_other, d5 + 0.1);
}

TEST(ScanContext, YawSignFollowsTheCandidateFromQueryConvention) {
  // One post at azimuth 40 deg in the candidate, at 10 deg in the query: the query's body is
  // turned 30 deg left of the candidate's, T_candidate_query = Rz(+30 deg).
  ScanContextOptions o;
  o.num_sectors = 36;
  auto post = [](double azimuth_deg) {
    std::vector<Eigen::Vector3d> pts;
    const double a = core::DegToRad(azimuth_deg);
    for (double z = -1.0; z <= 3.0; z += 0.1) {
      pts.emplace_back(10.0 * std::cos(a), 10.0 * std::sin(a), z);
    }
    pts.emplace_back(20.0 * std::cos(a + 1.0), 20.0 * std::sin(a + 1.0), 0.5);  // a second one
    return pts;
  };
  const ScanContextMatch m =
      CompareScanContexts(MakeScanContext(post(15.0), o), MakeScanContext(post(45.0), o), -1);
  EXPECT_NEAR(m.distance, 0.0, 1e-9);
  EXPECT_NEAR(m.yaw_rad, core::DegToRad(30.0), 1e-9);
  EXPECT_EQ(m.shift, 3);
  // Turned right: a negative yaw.
  const ScanContextMatch r =
      CompareScanContexts(MakeScanContext(post(45.0), o), MakeScanContext(post(15.0), o), -1);
  EXPECT_NEAR(r.yaw_rad, core::DegToRad(-30.0), 1e-9);
}

// A LiDAR scan cast into the simulated forest from a level body at `p` with heading `yaw`,
// in that body's frame.
std::vector<Eigen::Vector3f> CastForestScan(const sim::World& world, const sim::LidarModel& lidar,
                                            const Eigen::Vector3d& p, double yaw,
                                            std::uint64_t seed) {
  sim::Route route;
  route.points = {p};
  route.attitude = sim::AttitudeMode::kLevel;
  route.fixed_yaw = true;
  route.yaw_rad = yaw;
  sim::TrajectoryTiming timing;
  timing.duration_s = 2.0;
  timing.ramp_s = 0.5;
  const sim::Trajectory hover(route, timing);
  const sim::LidarSimScan scan = lidar.Simulate(world, hover, core::SE3::Identity(), 0.5, 0, seed);
  std::vector<Eigen::Vector3f> out;
  out.reserve(scan.points.size());
  for (const auto& q : scan.points) out.push_back(q.position);
  return out;
}

TEST(ScanContextDatabase, FindsTheFirstLapOfASimulatedForestFlight) {
  // The forest's under-canopy route flies two laps of the same closed loop. Keyframes every
  // 1.5 m of the first lap go in; second-lap scans taken halfway between them, with the body
  // turned to a random heading, must match a first-lap keyframe within 2 m and the heading,
  // and no place 10 m or more away may come within the threshold.
  sim::SimOptions so;
  so.world = "forest";
  const sim::Scene scene =
      sim::BuildScene(so, core::LocalEnuFrame(core::Geodetic{38.57, -7.91, 180.0}));
  const std::vector<Eigen::Vector3d>& route = scene.route.points;
  ASSERT_GT(route.size(), 1000u);
  const std::size_t lap = (route.size() - 1) / 2;  // two laps of 720 points
  ASSERT_LT((route[0] - route[lap]).norm(), 0.5);
  sim::LidarOptions lo;
  lo.azimuth_step_deg = 1.0;  // 360 columns: plenty for 60 sectors, and fast
  const sim::LidarModel lidar(lo);
  ScanContextOptions o;
  o.max_radius_m = 40.0;  // the forest is 80 m across
  o.exclude_recent_keyframes = 0;
  o.min_age_s = 0.0;
  o.tree_rebuild_every = 7;
  ScanContextDatabase db(o);
  const std::size_t step = 10;  // route points are 0.15 m apart
  std::vector<Eigen::Vector3d> keyframe_positions;
  for (std::size_t k = 0; k < lap; k += step) {
    const std::size_t id = keyframe_positions.size();
    const double heading =
        std::atan2(route[k + 1].y() - route[k].y(), route[k + 1].x() - route[k].x());
    db.Add(static_cast<std::int64_t>(id), static_cast<core::Timestamp>(id) * 1'000'000'000,
           MakeScanContext(CastForestScan(*scene.world, lidar, route[k], heading, 100 + id), o));
    keyframe_positions.push_back(route[k]);
  }
  ASSERT_EQ(db.size(), keyframe_positions.size());
  sim::Rng rng(sim::StreamSeed(5, 1));
  int found = 0, queries = 0;
  double best_true = 1.0, worst_true = 0.0, worst_yaw_deg = 0.0, best_wrong = 1.0;
  for (std::size_t k = lap + step / 2; k + 1 < route.size(); k += step) {
    const double yaw = rng.Uniform(-M_PI, M_PI);
    const ScanContext q =
        MakeScanContext(CastForestScan(*scene.world, lidar, route[k], yaw, 900 + k), o);
    const PlaceQuery r = db.Query(q, 1'000'000'000'000LL);
    ASSERT_FALSE(r.candidates.empty());
    ++queries;
    const PlaceCandidate& best = r.candidates.front();
    const double off_m = (keyframe_positions[static_cast<std::size_t>(best.id)] - route[k]).norm();
    // The body turned by yaw in the world, the keyframe by its heading h: T_kf_query = Rz(yaw - h).
    const std::size_t kf = static_cast<std::size_t>(best.id) * step;
    const double heading =
        std::atan2(route[kf + 1].y() - route[kf].y(), route[kf + 1].x() - route[kf].x());
    const double yaw_err = std::abs(WrapAngle(best.yaw_rad - (yaw - heading)));
    // No keyframe of another place (10 m or more away) is as close as the threshold.
    double wrong = 1.0;
    for (std::size_t i = 0; i < db.size(); ++i) {
      if ((keyframe_positions[i] - route[k]).norm() > 10.0) {
        wrong = std::min(wrong, CompareScanContexts(q, db.descriptor(i), -1).distance);
      }
    }
    best_wrong = std::min(best_wrong, wrong);
    if (off_m < 2.0 && r.match) {
      ++found;
      best_true = std::min(best_true, best.distance);
      worst_true = std::max(worst_true, best.distance);
      worst_yaw_deg = std::max(worst_yaw_deg, core::RadToDeg(yaw_err));
    }
    EXPECT_LT(off_m, 2.0) << "query at route point " << k << ": best keyframe " << best.id
                          << " distance " << best.distance;
    EXPECT_TRUE(r.match.has_value()) << "query at route point " << k << ": " << best.distance;
    EXPECT_LT(yaw_err, 1.5 * kSector) << "query at route point " << k;
    EXPECT_GT(wrong, o.distance_threshold) << "query at route point " << k;
  }
  std::printf(
      "forest: %d of %d second-lap scans matched their place at distances %.3f-%.3f, worst "
      "yaw error %.1f deg; nearest other place %.3f\n",
      found, queries, best_true, worst_true, worst_yaw_deg, best_wrong);
  EXPECT_GE(queries, 60);
}

TEST(ScanContextDatabase, AnswersDoNotDependOnWhenTheTreeWasRebuilt) {
  sim::Rng rng(sim::StreamSeed(3, 2));
  ScanContextOptions o;
  o.exclude_recent_keyframes = 4;
  o.min_age_s = 0.0;
  std::vector<ScanContext> descriptors;
  for (int k = 0; k < 120; ++k) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 300; ++i) {
      pts.emplace_back(rng.Uniform(-60.0, 60.0), rng.Uniform(-60.0, 60.0), rng.Uniform(-1.5, 6.0));
    }
    descriptors.push_back(MakeScanContext(pts, o));
  }
  std::vector<std::vector<std::int64_t>> answers;
  for (int every : {1, 7, 50, 1000}) {
    o.tree_rebuild_every = every;
    ScanContextDatabase db(o);
    std::vector<std::int64_t> ids;
    for (std::size_t k = 0; k < descriptors.size(); ++k) {
      db.Add(static_cast<std::int64_t>(k), static_cast<core::Timestamp>(k), descriptors[k]);
      for (const PlaceCandidate& c : db.Query(descriptors[(k * 37) % (k + 1)], 0).candidates) {
        ids.push_back(c.id);
      }
      ids.push_back(-1);
    }
    answers.push_back(ids);
  }
  for (std::size_t a = 1; a < answers.size(); ++a) EXPECT_EQ(answers[a], answers[0]);
}

// Descriptors of one place, slightly varied per keyframe.
std::vector<ScanContext> SamePlace(int count, const ScanContextOptions& o) {
  std::vector<ScanContext> out;
  for (int k = 0; k < count; ++k) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 200; ++i) {
      const double a = 0.1 * i, r = 2.0 + 0.3 * i;
      pts.emplace_back(r * std::cos(a), r * std::sin(a), 1.0 + std::sin(0.7 * i) + 0.01 * k);
    }
    out.push_back(MakeScanContext(pts, o));
  }
  return out;
}

TEST(ScanContextDatabase, RecentKeyframesAreNeverCandidates) {
  ScanContextOptions o;
  o.exclude_recent_keyframes = 5;
  o.min_age_s = 0.0;
  {
    ScanContextDatabase db(o);
    const auto d = SamePlace(12, o);
    for (int k = 0; k < 12; ++k) db.Add(k, k * 1'000'000'000LL, d[static_cast<std::size_t>(k)]);
    const PlaceQuery r = db.Query(d.back(), 11'000'000'000LL);
    EXPECT_EQ(r.eligible, 7u);
    ASSERT_FALSE(r.candidates.empty());
    for (const auto& c : r.candidates) EXPECT_LT(c.id, 7);
    ASSERT_TRUE(r.match.has_value());
    EXPECT_EQ(r.match->id, 6);  // the most similar of the old enough ones
  }
  // By age: keyframes 1 s apart, 3.5 s at least.
  o.exclude_recent_keyframes = 0;
  o.min_age_s = 3.5;
  ScanContextDatabase db(o);
  const auto d = SamePlace(12, o);
  for (int k = 0; k < 12; ++k) db.Add(k, k * 1'000'000'000LL, d[static_cast<std::size_t>(k)]);
  const PlaceQuery r = db.Query(d.back(), 11'000'000'000LL);
  EXPECT_EQ(r.eligible, 8u);  // stamps 0..7 s
  for (const auto& c : r.candidates) EXPECT_LE(c.id, 7);
  // Too young a database: nothing to propose.
  EXPECT_TRUE(db.Query(d.back(), 3'000'000'000LL).candidates.empty());
  // Stamps must not go back.
  EXPECT_THROW(db.Add(99, 0, d[0]), core::Error);
}

TEST(ScanContext, EmptyAndNonFinitePointsAreHandled) {
  const ScanContextOptions o;
  const ScanContext empty = MakeScanContext(std::vector<Eigen::Vector3f>{}, o);
  EXPECT_EQ(empty.points_used, 0u);
  EXPECT_EQ(empty.bins.size(), 20u * 60u);
  for (float b : empty.bins) EXPECT_EQ(b, 0.0f);
  const ScanContextMatch m = CompareScanContexts(empty, empty);
  EXPECT_EQ(m.distance, 1.0);
  EXPECT_EQ(m.columns_compared, 0);

  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<Eigen::Vector3f> clean = {{5, 0, 1}, {0, 7, 2}, {-3, -3, 0.5f}, {100, 0, 9}};
  std::vector<Eigen::Vector3f> dirty = clean;
  dirty.insert(dirty.begin() + 1, Eigen::Vector3f(nan, 1, 1));
  dirty.emplace_back(1, inf, 0);
  dirty.emplace_back(1, 1, nan);
  const ScanContext a = MakeScanContext(clean, o), b = MakeScanContext(dirty, o);
  EXPECT_EQ(a.points_used, 3u);  // the 100 m point is beyond max_radius_m
  EXPECT_EQ(b.points_used, a.points_used);
  EXPECT_EQ(a.bins, b.bins);
  for (float v : b.bins) EXPECT_TRUE(std::isfinite(v));

  ScanContextDatabase db(o);
  const PlaceQuery none = db.Query(empty, 0);  // empty database
  EXPECT_TRUE(none.candidates.empty());
  EXPECT_FALSE(none.match.has_value());
  db.Add(1, 0, empty);
  const PlaceQuery r = db.Query(a, 100'000'000'000LL);
  EXPECT_EQ(r.eligible, 0u);  // one keyframe, within the 50 most recent
}

TEST(ScanContext, RejectsBadOptionsAndMismatchedDescriptors) {
  ScanContextOptions o;
  o.num_rings = 0;
  EXPECT_THROW(MakeScanContext(std::vector<Eigen::Vector3d>{}, o), core::Error);
  o = ScanContextOptions{};
  o.max_radius_m = -1.0;
  try {
    ScanContextDatabase db(o);
    ADD_FAILURE() << "expected a config error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kConfig);
    EXPECT_EQ(e.location().key, "max_radius_m");
  }
  ScanContextOptions small;
  small.num_sectors = 30;
  const ScanContext a = MakeScanContext(std::vector<Eigen::Vector3d>{{1, 1, 1}}, small);
  const ScanContext b =
      MakeScanContext(std::vector<Eigen::Vector3d>{{1, 1, 1}}, ScanContextOptions{});
  EXPECT_THROW(CompareScanContexts(a, b), core::Error);
  ScanContextDatabase db{ScanContextOptions{}};
  EXPECT_THROW(db.Add(0, 0, a), core::Error);
  // A stored descriptor comes back whole from its bins.
  const ScanContext c = ScanContextFromBins(a.num_rings, a.num_sectors, a.bins);
  EXPECT_EQ(c.ring_key, a.ring_key);
  EXPECT_EQ(c.sector_key, a.sector_key);
  EXPECT_EQ(c.column_norm, a.column_norm);
  EXPECT_THROW(ScanContextFromBins(20, 60, std::vector<float>(10, 0.0f)), core::Error);
}

}  // namespace
}  // namespace fieldslam::frontends::loop
