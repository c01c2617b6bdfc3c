// The GNSS frontend (frontends/gnss/gnss_frontend.hpp) against a recording estimator context:
// WGS84 fixes to ENU at an origin chosen from agreeing early fixes, the accuracy weighting of each
// fix's covariance, the sanity checks and the jump test before the alignment, the world-to-geo
// alignment (full, yaw-only, with the clock offset search) and the chi-square gate after it, with
// its re-acquisition after a run of consistent rejected fixes, and counters that count the log.
#include "frontends/gnss/gnss_frontend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/geodesy.hpp"
#include "core/se3.hpp"
#include "core/time.hpp"
#include "test/support/recording_context.hpp"

namespace fieldslam::frontends::gnss {
namespace {

constexpr core::Timestamp kSecond = 1'000'000'000;

core::GnssFix LocalFix(double t_s, const Eigen::Vector3d& p, double h = 0.5, double v = 0.8) {
  core::GnssFix f;
  f.stamp_ns = static_cast<core::Timestamp>(std::llround(t_s * 1e9));
  f.local = true;
  f.local_position_m = p;
  f.horizontal_accuracy_m = h;
  f.vertical_accuracy_m = v;
  return f;
}

core::GnssFix GeoFix(double t_s, double lat, double lon, double alt) {
  core::GnssFix f;
  f.stamp_ns = static_cast<core::Timestamp>(std::llround(t_s * 1e9));
  f.latitude_deg = lat;
  f.longitude_deg = lon;
  f.altitude_m = alt;
  f.horizontal_accuracy_m = 1.0;
  f.vertical_accuracy_m = 2.0;
  return f;
}

bool Logged(const test::RecordingContext& ctx, const std::string& needle) {
  return ctx.logger->Contains(needle);
}

/// Log lines containing `needle`.
std::size_t Lines(const test::RecordingContext& ctx, const std::string& needle) {
  std::size_t n = 0;
  for (const auto& r : ctx.logger->records())
    n += r.message.find(needle) != std::string::npos ? 1 : 0;
  return n;
}

/// The counters match the log: one line per rejection and per re-acquisition, every fix
/// accepted or rejected once.
void ExpectCountersMatchTheLog(const GnssFrontend& frontend, const test::RecordingContext& ctx) {
  const core::Counters c = frontend.Diagnostics();
  EXPECT_EQ(c.ValueOr("rejected", 0.0), static_cast<double>(Lines(ctx, " rejected: ")));
  EXPECT_EQ(c.ValueOr("reacquired", 0.0), static_cast<double>(Lines(ctx, "gnss: re-acquired")));
  EXPECT_EQ(c.ValueOr("accepted", 0.0), static_cast<double>(ctx.positions.size()));
  EXPECT_EQ(c.ValueOr("fixes", 0.0), c.ValueOr("accepted", 0.0) + c.ValueOr("rejected", 0.0) +
                                         c.ValueOr("unused_before_alignment", 0.0));
}

/// A body on a circle of radius 20 m at 2 m/s in the world, level, heading along the path.
core::NavState OnCircle(core::Timestamp stamp) {
  const double t = static_cast<double>(stamp) * 1e-9;
  const double a = 2.0 * t / 20.0;
  core::NavState s;
  s.stamp_ns = stamp;
  s.T_world_body =
      core::SE3(Eigen::Matrix3d(Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ())),
                Eigen::Vector3d(20.0 * std::cos(a), 20.0 * std::sin(a), 3.0));
  return s;
}

/// A body speeding up along a wavy path (on a circle at constant speed a clock offset would be
/// a rotation about its centre, not observable apart from the yaw).
core::NavState OnWavyPath(core::Timestamp stamp) {
  const double t = static_cast<double>(stamp) * 1e-9;
  core::NavState s;
  s.stamp_ns = stamp;
  s.T_world_body.translation =
      Eigen::Vector3d(2.0 * t + 0.05 * t * t, 8.0 * std::sin(0.25 * t), 3.0);
  return s;
}

/// A context already aligned (world = geo) with the body resting at the origin.
test::RecordingContext AlignedAtRest() {
  test::RecordingContext ctx;
  ctx.alignments.push_back(GeoAlignment{});
  ctx.predict = [](core::Timestamp t) {
    core::NavState s;
    s.stamp_ns = t;
    return std::optional<core::NavState>(s);
  };
  return ctx;
}

TEST(GnssFrontend, Wgs84FixesBecomeEnuAtTheFirstOfFiveAgreeingFixes) {
  GnssOptions o;
  o.alignment = "none";  // world = ENU: every accepted fix goes straight to the graph
  GnssFrontend frontend(o);
  test::RecordingContext ctx;
  const double lat0 = 48.1, lon0 = 11.5, alt0 = 520.0;
  core::GnssFix bad = GeoFix(0.5, 10.0, 10.0, 0.0);
  bad.status = core::GnssFix::Status::kNoFix;
  frontend.Consume(bad, ctx);  // no origin from a fix the receiver itself calls bad
  EXPECT_FALSE(ctx.origin.has_value());
  EXPECT_TRUE(Logged(ctx, "receiver reports no fix"));

  frontend.Consume(GeoFix(1.0, lat0, lon0, alt0), ctx);
  frontend.Consume(GeoFix(2.0, lat0 + 0.0001, lon0 + 0.0002, alt0 + 1.5), ctx);
  // The origin waits for gnss.origin_min_fixes agreeing fixes (5), then is the earliest.
  EXPECT_FALSE(ctx.origin.has_value());
  for (int k = 3; k <= 5; ++k) frontend.Consume(GeoFix(k, lat0 + 0.0001, lon0 + 0.0002, alt0), ctx);
  ASSERT_TRUE(ctx.origin.has_value());
  EXPECT_DOUBLE_EQ(ctx.origin->latitude_deg, lat0);
  EXPECT_DOUBLE_EQ(ctx.origin->longitude_deg, lon0);
  EXPECT_DOUBLE_EQ(ctx.origin->altitude_m, alt0);
  ASSERT_EQ(ctx.alignments.size(), 1u);
  EXPECT_FALSE(ctx.alignments[0].estimate_alignment);
  ASSERT_EQ(ctx.positions.size(), 5u);
  EXPECT_LT(ctx.positions[0].p_geo.norm(), 1e-9) << "the first good fix is the ENU origin";
  const core::LocalEnuFrame enu(core::Geodetic{lat0, lon0, alt0});
  const Eigen::Vector3d expected =
      enu.ToEnu(core::Geodetic{lat0 + 0.0001, lon0 + 0.0002, alt0 + 1.5});
  EXPECT_LT((ctx.positions[1].p_geo - expected).norm(), 1e-6);
  // 0.0001 deg of latitude is about 11.1 m north, 0.0002 deg of longitude at 48.1 deg about
  // 14.9 m east.
  EXPECT_NEAR(ctx.positions[1].p_geo.y(), 11.1, 0.1);
  EXPECT_NEAR(ctx.positions[1].p_geo.x(), 14.9, 0.1);
  EXPECT_NEAR(ctx.positions[1].p_geo.z(), 1.5, 0.01);
  EXPECT_EQ(ctx.positions[1].stamp_ns, 2 * kSecond);
}

TEST(GnssFrontend, CovarianceFollowsTheReportedAccuraciesScaledAndFloored) {
  GnssOptions o;
  o.accuracy_scale = 2.0;
  o.min_sigma_m = 0.05;
  o.default_horizontal_sigma_m = 3.0;
  o.default_vertical_sigma_m = 4.0;
  o.lever_arm_m = {0.1, -0.2, 0.3};
  GnssFrontend frontend(o);
  std::string why;
  const auto both = frontend.ToConstraint(LocalFix(1.0, {1, 2, 3}, 0.5, 0.8), &why);
  ASSERT_TRUE(both) << why;
  EXPECT_TRUE(
      both->covariance.isApprox(Eigen::Vector3d(1.0, 1.0, 2.56).asDiagonal().toDenseMatrix()))
      << both->covariance;
  EXPECT_TRUE(both->p_body_antenna.isApprox(Eigen::Vector3d(0.1, -0.2, 0.3)));
  EXPECT_TRUE(both->p_geo.isApprox(Eigen::Vector3d(1, 2, 3)));

  // No accuracy reported: the configured defaults, unscaled.
  const auto none = frontend.ToConstraint(LocalFix(2.0, {0, 0, 0}, 0.0, 0.0), &why);
  ASSERT_TRUE(none) << why;
  EXPECT_TRUE(
      none->covariance.isApprox(Eigen::Vector3d(9.0, 9.0, 16.0).asDiagonal().toDenseMatrix()))
      << none->covariance;
  // Only the horizontal reported: the vertical is 1.5 times the (scaled) horizontal.
  const auto horizontal = frontend.ToConstraint(LocalFix(3.0, {0, 0, 0}, 0.5, 0.0), &why);
  ASSERT_TRUE(horizontal) << why;
  EXPECT_NEAR(horizontal->covariance(2, 2), 1.5 * 1.5, 1e-12);
  // An optimistic receiver is floored at min_sigma_m.
  const auto tiny = frontend.ToConstraint(LocalFix(4.0, {0, 0, 0}, 0.001, 0.002), &why);
  ASSERT_TRUE(tiny) << why;
  EXPECT_NEAR(tiny->covariance(0, 0), 0.05 * 0.05, 1e-15);
  EXPECT_NEAR(tiny->covariance(2, 2), 0.05 * 0.05, 1e-15);
}

TEST(GnssFrontend, BadFixesAreRejectedWithAReason) {
  GnssOptions o;
  o.max_accuracy_m = 10.0;
  GnssFrontend frontend(o);
  std::string why;
  EXPECT_FALSE(frontend.ToConstraint(LocalFix(1.0, {0, 0, 0}, 11.0, 1.0), &why));
  EXPECT_NE(why.find("worse than gnss.max_accuracy_m"), std::string::npos) << why;
  EXPECT_FALSE(frontend.ToConstraint(LocalFix(1.0, {0, 0, 0}, -1.0, 1.0), &why));
  EXPECT_NE(why.find("negative"), std::string::npos) << why;
  EXPECT_FALSE(frontend.ToConstraint(LocalFix(1.0, {NAN, 0, 0}), &why));
  EXPECT_EQ(why, "non-finite position or accuracy");
  EXPECT_FALSE(frontend.ToConstraint(GeoFix(1.0, 91.0, 0.0, 0.0), &why));
  EXPECT_EQ(why, "latitude/longitude out of range");

  test::RecordingContext ctx;
  o.alignment = "none";
  GnssFrontend running(o);
  running.Consume(LocalFix(2.0, {0, 0, 0}), ctx);
  running.Consume(LocalFix(2.0, {0.1, 0, 0}), ctx);  // not after the previous fix
  running.Consume(LocalFix(1.5, {0.1, 0, 0}), ctx);  // before it
  EXPECT_EQ(ctx.positions.size(), 1u);
  EXPECT_TRUE(Logged(ctx, "stamp not after the previous fix"));
  GnssOptions two_values;
  two_values.lever_arm_m = {1.0, 2.0};
  EXPECT_THROW(GnssFrontend{two_values}, core::Error) << "a lever arm needs 3 values";
}

TEST(GnssFrontend, AJumpFasterThanMaxSpeedIsRejectedBeforeTheAlignment) {
  GnssOptions o;
  o.alignment = "full";
  o.alignment_min_travel_m = 1e6;  // keeps buffering: the jump test is the only check
  o.max_speed_mps = 10.0;
  GnssFrontend frontend(o);
  test::RecordingContext ctx;
  frontend.Consume(LocalFix(0.0, {0, 0, 0}, 0.1, 0.1), ctx);
  frontend.Consume(LocalFix(1.0, {9.0, 0, 0}, 0.1, 0.1), ctx);   // 9 m/s: fine
  frontend.Consume(LocalFix(2.0, {30.0, 0, 0}, 0.1, 0.1), ctx);  // 21 m in 1 s: a jump
  EXPECT_TRUE(Logged(ctx, "jump of 21 m in 1 s")) << "the jump names its size and time";
  // The jump is measured from the previous accepted fix, not from the rejected one.
  frontend.Consume(LocalFix(3.0, {27.0, 0, 0}, 0.1, 0.1), ctx);  // 18 m in 2 s from 9 m
  EXPECT_EQ(ctx.logger->Count(core::LogLevel::kWarning), 1u);
  EXPECT_TRUE(ctx.positions.empty()) << "nothing goes to the graph before the alignment";
  EXPECT_TRUE(ctx.alignments.empty());
}

TEST(GnssFrontend, FullAlignmentFromBufferedFixesThenTheirConstraints) {
  GnssOptions o;
  o.alignment = "full";
  o.alignment_min_fixes = 5;
  o.alignment_min_travel_m = 20.0;
  GnssFrontend frontend(o);
  test::RecordingContext ctx;
  ctx.predict = [](core::Timestamp t) { return std::optional<core::NavState>(OnCircle(t)); };
  const core::SE3 T_geo_world(Eigen::Matrix3d(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                                              Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX())),
                              Eigen::Vector3d(100.0, -50.0, 7.0));
  int fed = 0;
  for (double t = 0.0; t <= 20.0 && ctx.alignments.empty(); t += 1.0, ++fed) {
    const Eigen::Vector3d p_world = OnCircle(core::FromSeconds(t)).T_world_body.translation;
    frontend.Consume(LocalFix(t, T_geo_world * p_world, 0.1, 0.1), ctx);
  }
  ASSERT_EQ(ctx.alignments.size(), 1u) << "no alignment after 20 s on the circle";
  const GeoAlignment& a = ctx.alignments[0];
  EXPECT_FALSE(a.yaw_only);
  EXPECT_TRUE(a.estimate_alignment);
  EXPECT_LT((a.T_geo_world.translation - T_geo_world.translation).norm(), 1e-6);
  EXPECT_LT(a.T_geo_world.rotation.angularDistance(T_geo_world.rotation), 1e-6);
  // Every buffered fix becomes a constraint once aligned, in order.
  ASSERT_EQ(static_cast<int>(ctx.positions.size()), fed);
  for (std::size_t i = 1; i < ctx.positions.size(); ++i)
    EXPECT_LT(ctx.positions[i - 1].stamp_ns, ctx.positions[i].stamp_ns);
  EXPECT_TRUE(Logged(ctx, "aligned world to geo-frame (full)"));
  EXPECT_GE(fed, 5);
}

TEST(GnssFrontend, GravityAlignedWorldGetsAYawOnlyAlignmentAndTheClockOffset) {
  GnssOptions o;  // alignment auto: yaw with an IMU (gravity-aligned world)
  o.alignment_min_fixes = 5;
  o.alignment_min_travel_m = 20.0;
  o.time_offset_search_s = 0.2;
  GnssFrontend frontend(o);
  test::RecordingContext ctx;
  ctx.gravity_aligned = true;
  ctx.predict = [](core::Timestamp t) { return std::optional<core::NavState>(OnWavyPath(t)); };
  const core::SE3 T_geo_world(Eigen::Matrix3d(Eigen::AngleAxisd(-1.2, Eigen::Vector3d::UnitZ())),
                              Eigen::Vector3d(3.0, 4.0, -2.0));
  // The receiver's clock is 0.1 s behind: a fix stamped t was taken at sensor time t + 0.1 s.
  const double offset = 0.1;
  for (double t = 0.0; t <= 20.0 && ctx.alignments.empty(); t += 1.0) {
    const Eigen::Vector3d p_world =
        OnWavyPath(core::FromSeconds(t + offset)).T_world_body.translation;
    frontend.Consume(LocalFix(t, T_geo_world * p_world, 0.1, 0.1), ctx);
  }
  ASSERT_EQ(ctx.alignments.size(), 1u);
  const GeoAlignment& a = ctx.alignments[0];
  EXPECT_TRUE(a.yaw_only);
  EXPECT_NEAR(a.time_offset_s, offset, 1e-9);
  EXPECT_LT((a.T_geo_world.translation - T_geo_world.translation).norm(), 1e-6);
  EXPECT_LT(a.T_geo_world.rotation.angularDistance(T_geo_world.rotation), 1e-6);
  EXPECT_TRUE(Logged(ctx, "aligned world to geo-frame (yaw)"));
}

TEST(GnssFrontend, TheChiSquareGateRejectsAnInconsistentFixAndAConsistentRunReacquires) {
  GnssOptions o;
  o.alignment = "full";
  o.gate_chi2 = 16.27;
  o.gate_prediction_sigma_m = 0.5;
  o.gate_sigma_growth_mps = 0.0;  // the prediction's sigma stays 0.5 m
  o.gate_drift_fraction = 0.0;
  o.reacquire_after_rejections = 3;
  GnssFrontend frontend(o);
  test::RecordingContext ctx = AlignedAtRest();
  // Fix sigma 0.3 m everywhere, prediction 0.5 m: S = 0.34 m^2 per axis; d2 = |nu|^2 / 0.34.
  const double s2 = 0.3 * 0.3 + 0.5 * 0.5;
  const double at_gate = std::sqrt(16.27 * s2);  // innovation on the gate, m
  frontend.Consume(LocalFix(1.0, {0.0, 0.0, 0.0}, 0.3, 0.3), ctx);
  frontend.Consume(LocalFix(2.0, {0.99 * at_gate, 0.0, 0.0}, 0.3, 0.3), ctx);
  ASSERT_EQ(ctx.positions.size(), 2u) << "inside the gate: accepted";
  frontend.Consume(LocalFix(3.0, {0.0, 1.01 * at_gate, 0.0}, 0.3, 0.3), ctx);
  EXPECT_EQ(ctx.positions.size(), 2u) << "outside the gate: held";
  // Two more fixes agreeing with that one (the prediction drifted, not the receiver): with the
  // third the run re-acquires and all three go to the graph.
  frontend.Consume(LocalFix(4.0, {0.0, 1.01 * at_gate, 0.0}, 0.3, 0.3), ctx);
  EXPECT_EQ(ctx.positions.size(), 2u);
  frontend.Consume(LocalFix(5.0, {0.0, 1.01 * at_gate, 0.0}, 0.3, 0.3), ctx);
  ASSERT_EQ(ctx.positions.size(), 5u);
  EXPECT_EQ(ctx.positions[2].stamp_ns, 3 * kSecond);
  EXPECT_EQ(ctx.positions[4].stamp_ns, 5 * kSecond);
  EXPECT_TRUE(Logged(ctx, "re-acquired"));
}

TEST(GnssFrontend, TheGateWidensWithTheTimeSinceTheLastAcceptedFix) {
  GnssOptions o;
  o.alignment = "full";
  o.gate_prediction_sigma_m = 0.5;
  o.gate_sigma_growth_mps = 0.5;
  GnssFrontend frontend(o);
  test::RecordingContext ctx = AlignedAtRest();
  frontend.Consume(LocalFix(1.0, {0, 0, 0}, 0.3, 0.3), ctx);
  // 5 m off: far outside the gate 1 s later (sigma 1 m), inside after a 19 s outage (10 m).
  frontend.Consume(LocalFix(2.0, {5.0, 0, 0}, 0.3, 0.3), ctx);
  EXPECT_EQ(ctx.positions.size(), 1u);
  frontend.Consume(LocalFix(20.0, {5.0, 0, 0}, 0.3, 0.3), ctx);
  EXPECT_EQ(ctx.positions.size(), 2u);
}

TEST(GnssFrontend, AFirstFixAKilometreOffIsNotTheOriginAndTheGoodFixesAfterItCount) {
  GnssOptions o;
  o.alignment = "none";
  GnssFrontend frontend(o);
  test::RecordingContext ctx;
  const double lat0 = 38.57, lon0 = -7.91, alt0 = 180.0;
  // 0.009 deg of latitude is about 1 km north.
  frontend.Consume(GeoFix(0.0, lat0 + 0.009, lon0, alt0), ctx);
  for (int k = 1; k <= 20; ++k) frontend.Consume(GeoFix(0.2 * k, lat0 + 1e-6 * k, lon0, alt0), ctx);
  ASSERT_TRUE(ctx.origin.has_value());
  EXPECT_DOUBLE_EQ(ctx.origin->latitude_deg, lat0 + 1e-6) << "the earliest agreeing fix";
  EXPECT_EQ(ctx.positions.size(), 20u) << "every good fix goes on, none is a jump";
  EXPECT_TRUE(Logged(ctx, "disagrees with the fixes the ENU origin was chosen from"));
  EXPECT_EQ(frontend.Diagnostics().ValueOr("rejected", 0.0), 1.0);
  ExpectCountersMatchTheLog(frontend, ctx);
}

TEST(GnssFrontend, AfterAnOutageTheDriftedPredictionReacquiresAndTracksTheFixes) {
  GnssOptions o;
  o.alignment = "full";
  GnssFrontend frontend(o);
  test::RecordingContext ctx = AlignedAtRest();
  // Fixes at rest at the origin; after a 30 s outage the prediction is 80 m off (outside even the
  // grown gate) and still drifting at 2 m/s (the odometry ran away), catching up only slowly.
  double drift_m = 0.0;
  ctx.predict = [&drift_m](core::Timestamp t) {
    core::NavState s;
    s.stamp_ns = t;
    s.T_world_body.translation = Eigen::Vector3d(drift_m, 0.0, 0.0);
    return std::optional<core::NavState>(s);
  };
  for (int k = 0; k < 10; ++k) frontend.Consume(LocalFix(0.2 * k, {0, 0, 0}, 0.3, 0.3), ctx);
  ASSERT_EQ(ctx.positions.size(), 10u);
  for (int k = 0; k < 50; ++k) {
    const double t = 32.0 + 0.2 * k;
    drift_m = 80.0 + 2.0 * 0.2 * k;
    if (k == 20) {  // an outlier 8 m off while the gate tracks the offset
      frontend.Consume(LocalFix(t, {0, 8.0, 0}, 0.3, 0.3), ctx);
      continue;
    }
    frontend.Consume(LocalFix(t, {0, 0, 0}, 0.3, 0.3), ctx);
  }
  EXPECT_EQ(frontend.Diagnostics().ValueOr("reacquired", 0.0), 1.0);
  EXPECT_EQ(ctx.positions.size(), 10u + 49u) << "all good fixes after the outage accepted";
  EXPECT_EQ(frontend.Diagnostics().ValueOr("rejected", 0.0), 1.0) << "the outlier";
  EXPECT_TRUE(Logged(ctx, "fix at t=1700000000") || Logged(ctx, "rejected: innovation"));
  ExpectCountersMatchTheLog(frontend, ctx);
}

TEST(GnssFrontend, ARunThatBreaksOffIsRejectedWithTheGatesReason) {
  GnssOptions o;
  o.alignment = "full";
  o.reacquire_after_rejections = 5;
  GnssFrontend frontend(o);
  test::RecordingContext ctx = AlignedAtRest();
  frontend.Consume(LocalFix(0.0, {0, 0, 0}, 0.3, 0.3), ctx);
  // Outliers scattered 20-40 m in different directions: no run agrees, none re-acquires.
  const Eigen::Vector3d off[] = {{20, 0, 0}, {0, 30, 0}, {-25, 5, 0}, {10, -40, 0}};
  for (int k = 0; k < 4; ++k) frontend.Consume(LocalFix(0.2 * (k + 1), off[k], 0.3, 0.3), ctx);
  frontend.Consume(LocalFix(1.0, {0, 0, 0}, 0.3, 0.3), ctx);
  EXPECT_EQ(ctx.positions.size(), 2u);
  EXPECT_EQ(frontend.Diagnostics().ValueOr("reacquired", 0.0), 0.0);
  EXPECT_EQ(Lines(ctx, "innovation chi-square"), 4u);
  // A run the data ends in is rejected at Finish.
  frontend.Consume(LocalFix(1.2, {30, 0, 0}, 0.3, 0.3), ctx);
  frontend.Finish(ctx);
  EXPECT_TRUE(Logged(ctx, "the data ended before the run re-acquired"));
  ExpectCountersMatchTheLog(frontend, ctx);
}

TEST(GnssFrontend, AFixPassingThroughTheGrownGateMakesTheNextOnesTrackItsOffset) {
  GnssOptions o;
  o.alignment = "full";
  GnssFrontend frontend(o);
  test::RecordingContext ctx = AlignedAtRest();
  double drift_m = 0.0;
  ctx.predict = [&drift_m](core::Timestamp t) {
    core::NavState s;
    s.stamp_ns = t;
    s.T_world_body.translation = Eigen::Vector3d(0.0, drift_m, 0.0);
    return std::optional<core::NavState>(s);
  };
  frontend.Consume(LocalFix(0.0, {0, 0, 0}, 0.3, 0.3), ctx);
  // 30 s later the prediction is 13 m off: inside the grown gate (sigma 15 m), far outside the
  // gate of the next fix 0.2 s later (sigma 1 m) unless that one is tested against the offset.
  drift_m = 13.0;
  for (int k = 0; k < 10; ++k) {
    frontend.Consume(LocalFix(30.0 + 0.2 * k, {0, 0, 0}, 0.3, 0.3), ctx);
    drift_m -= 0.5;  // the estimate catching up
  }
  EXPECT_EQ(ctx.positions.size(), 11u);
  EXPECT_EQ(frontend.Diagnostics().ValueOr("rejected", 0.0), 0.0);
  EXPECT_EQ(frontend.Diagnostics().ValueOr("reacquired", 0.0), 0.0) << "no run was needed";
  ExpectCountersMatchTheLog(frontend, ctx);
}

}  // namespace
}  // namespace fieldslam::frontends::gnss
