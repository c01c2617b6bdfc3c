// The estimator's LiDAR frontend: per-point deskew with the IMU propagation. A scan is
// held until its sweep's IMU samples arrived, registered with the propagated pose at each
// return's time, and its keyframe's relative pose follows; without per-point time or before the
// IMU runs it falls back to LidarOdometry's own model; a scan held at the end of the data is
// registered at Finish. The "IMU" is a fake EstimatorContext whose PredictState returns the
// true pose (an ideal propagation), so the test measures the deskew, not the IMU.
#include "frontends/lidar/lidar_frontend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <memory>
#include <set>
#include <vector>

#include "test/frontends/lidar/lidar_test_support.hpp"
#include "test/support/recording_context.hpp"

namespace fieldslam::frontends::lidar {
namespace {

using testing::Pose;
using testing::RotationErrorDeg;
using testing::TranslationError;

constexpr core::Timestamp kTenHz = 100'000'000;
constexpr core::Timestamp kImuPeriod = 5'000'000;  // 200 Hz
constexpr int kScans = 10;

// Strong motion: 4 m/s^2 forward from 1 m/s while the yaw rate grows from 0.2 to 3.2 rad/s
// (3 rad/s^2, a hand-held or multirotor turn).
core::SE3 TruthLidarAt(double t) {
  const double yaw = 0.2 * t + 1.5 * t * t;
  const core::SE3 motion(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                         Eigen::Vector3d(1.0 * t + 2.0 * t * t, 0.0, 0.0));
  return Pose(-12, -1, 0) * motion;
}

// The LiDAR on the body: turned 90 deg about z, with a lever arm.
core::SE3 BodyLidar() {
  return core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                   Eigen::Vector3d(0.2, 0.1, 0.3));
}

core::SE3 TruthBodyAt(double t) { return TruthLidarAt(t) * BodyLidar().Inverse(); }

double Seconds(core::Timestamp t) { return 1e-9 * static_cast<double>(t); }

// An estimator stand-in with an ideal motion model (the true pose), gravity aligned.
struct FakeContext : fieldslam::test::RecordingContext {
  FakeContext() {
    gravity_aligned = true;
    predict = [](core::Timestamp stamp) {
      core::NavState s;
      s.stamp_ns = stamp;
      s.T_world_body = TruthBodyAt(Seconds(stamp));
      return std::optional<core::NavState>(s);
    };
  }
};

// Feeds a measurement, then makes a keyframe at each new proposal (as the estimator does).
struct Harness {
  LidarFrontend frontend;
  FakeContext ctx;
  std::optional<core::Timestamp> last_keyframe;

  explicit Harness(const LidarFrontendOptions& o, const LidarOdometryOptions& lo = {})
      : frontend(lo, o, BodyLidar(), core::NullLogger()) {}
  void Feed(const core::Measurement& m) {
    frontend.Consume(m, ctx);
    KeyframesAtProposals();
  }
  void Finish() {
    frontend.Finish(ctx);
    KeyframesAtProposals();
  }
  void KeyframesAtProposals() {
    for (const core::Timestamp p : ctx.proposals) {
      if (last_keyframe && p <= *last_keyframe) continue;
      frontend.OnKeyframe(last_keyframe, p, ctx);
      last_keyframe = p;
    }
    ctx.proposals.clear();
  }
};

core::Measurement ScanAt(int k, bool timed = true) {
  const double t0 = 0.1 * k;
  core::LidarScan scan = testing::SimulateScanAlong(
      testing::Courtyard(), [t0](double t) { return TruthLidarAt(t0 + t); }, {}, k * kTenHz);
  scan.has_point_time = timed;
  return std::make_shared<const core::LidarScan>(std::move(scan));
}

core::Measurement ImuAt(core::Timestamp stamp) {
  core::ImuSample s;
  s.stamp_ns = stamp;
  return s;
}

struct Errors {
  double rms_mm = 0.0;
  double rms_deg = 0.0;
  double worst_mm = 0.0;
  double worst_deg = 0.0;
  double worst_relative_mm = 0.0;
  std::size_t frames = 0;
  std::size_t relative = 0;
};

// Scans and 200 Hz IMU samples in stamp order, then Finish; the per-frame body motion and
// the keyframe relative poses against the truth.
Errors RunMotion(const LidarFrontendOptions& o, const std::string& model) {
  LidarOdometryOptions lo;
  lo.deskew_model = model;
  Harness h(o, lo);
  for (int k = 0; k < kScans; ++k) {
    h.Feed(ScanAt(k));
    for (core::Timestamp t = kImuPeriod; t < kTenHz; t += kImuPeriod) h.Feed(ImuAt(k * kTenHz + t));
  }
  h.Finish();
  Errors e;
  e.frames = h.ctx.frames.size();
  e.relative = h.ctx.relative.size();
  for (int k = 1; k < kScans; ++k) {
    const auto a = h.ctx.frames.find((k - 1) * kTenHz);
    const auto b = h.ctx.frames.find(k * kTenHz);
    if (a == h.ctx.frames.end() || b == h.ctx.frames.end()) continue;
    const core::SE3 step = a->second.Inverse() * b->second;
    const core::SE3 truth = TruthBodyAt(0.1 * (k - 1)).Inverse() * TruthBodyAt(0.1 * k);
    std::cout << "  " << model << (o.imu_deskew ? " + IMU deskew" : "") << " frame " << k << ": "
              << 1000 * TranslationError(step, truth) << " mm, " << RotationErrorDeg(step, truth)
              << " deg\n";
    e.worst_mm = std::max(e.worst_mm, 1000 * TranslationError(step, truth));
    e.worst_deg = std::max(e.worst_deg, RotationErrorDeg(step, truth));
    e.rms_mm += std::pow(1000 * TranslationError(step, truth), 2) / (kScans - 1);
    e.rms_deg += std::pow(RotationErrorDeg(step, truth), 2) / (kScans - 1);
  }
  e.rms_mm = std::sqrt(e.rms_mm);
  e.rms_deg = std::sqrt(e.rms_deg);
  for (const auto& c : h.ctx.relative) {
    const core::SE3 truth =
        TruthBodyAt(Seconds(c.from_ns)).Inverse() * TruthBodyAt(Seconds(c.to_ns));
    e.worst_relative_mm =
        std::max(e.worst_relative_mm, 1000 * TranslationError(c.T_from_to, truth));
    EXPECT_TRUE(c.information.allFinite());
  }
  std::cout << model << (o.imu_deskew ? " + IMU deskew" : "") << ": per-frame error RMS "
            << e.rms_mm << " mm, " << e.rms_deg << " deg, worst " << e.worst_mm << " mm, "
            << e.worst_deg << " deg; " << e.relative << " relative poses, worst "
            << e.worst_relative_mm << " mm\n";
  return e;
}

// The IMU deskew must stay within a few mm per frame and at least halve the RMS error of
// constant velocity (deskewed with the previous interval's true motion); continuous time
// without the IMU is printed for comparison.
constexpr double kImuDeskewBoundMm = 10.0;

TEST(LidarFrontend, ImuDeskewBeatsConstantVelocityUnderStrongMotion) {
  LidarFrontendOptions imu;
  LidarFrontendOptions none;
  none.imu_deskew = false;
  const Errors with_imu = RunMotion(imu, "constant_velocity");
  const Errors cv = RunMotion(none, "constant_velocity");
  RunMotion(none, "continuous_time");
  EXPECT_EQ(with_imu.frames, static_cast<std::size_t>(kScans));
  EXPECT_EQ(with_imu.relative, static_cast<std::size_t>(kScans - 1));
  EXPECT_LT(with_imu.worst_mm, kImuDeskewBoundMm);
  EXPECT_LT(with_imu.worst_deg, 0.05);
  EXPECT_LT(with_imu.worst_relative_mm, kImuDeskewBoundMm);
  // The point of it.
  EXPECT_LT(with_imu.rms_mm, 0.5 * cv.rms_mm);
  EXPECT_LT(with_imu.rms_deg, 0.5 * cv.rms_deg);
}

TEST(LidarFrontend, ImuDeskewOverridesContinuousTime) {
  // The IMU motion replaces lidar.deskew_model whatever it is.
  const Errors e = RunMotion(LidarFrontendOptions{}, "continuous_time");
  EXPECT_EQ(e.frames, static_cast<std::size_t>(kScans));
  EXPECT_LT(e.worst_mm, kImuDeskewBoundMm);
}

TEST(LidarFrontend, AScanIsHeldUntilAMeasurementPastItsSweep) {
  Harness h{LidarFrontendOptions{}};
  h.Feed(ScanAt(0));
  EXPECT_TRUE(h.ctx.frames.empty());               // held: the sweep's IMU samples are missing
  EXPECT_EQ(h.last_keyframe, core::Timestamp{0});  // its keyframe was proposed at once
  h.Feed(ImuAt(50'000'000));                       // inside the sweep: still held
  EXPECT_TRUE(h.ctx.frames.empty());
  h.Feed(ImuAt(kTenHz - 1));  // past the last return (99.9 ms)
  EXPECT_EQ(h.ctx.frames.count(0), 1u);
}

TEST(LidarFrontend, AScanHeldAtTheEndOfTheDataIsRegisteredAtFinish) {
  Harness h{LidarFrontendOptions{}};
  for (int k = 0; k < 3; ++k) h.Feed(ScanAt(k));  // no IMU sample after the last
  EXPECT_EQ(h.ctx.frames.size(), 2u);
  EXPECT_EQ(h.ctx.relative.size(), 1u);
  h.Finish();
  ASSERT_EQ(h.ctx.frames.size(), 3u);
  ASSERT_EQ(h.ctx.relative.size(), 2u);
  const core::RelativePoseConstraint& c = h.ctx.relative.back();
  EXPECT_EQ(c.from_ns, kTenHz);
  EXPECT_EQ(c.to_ns, 2 * kTenHz);
  const core::SE3 truth = TruthBodyAt(0.1).Inverse() * TruthBodyAt(0.2);
  EXPECT_LT(TranslationError(c.T_from_to, truth), 0.01);
  EXPECT_EQ(h.frontend.Diagnostics().at("imu_deskewed"), 3.0);
}

// lidar_frontend.map_from_optimized: a window solve that moves the latest keyframe re-places
// the map and the frames not yet handed out, so the next relative pose starts from the
// optimized pose (the LIO-SAM way); a window with a non-finite pose changes nothing.
TEST(LidarFrontend, TheMapFollowsTheOptimizedWindow) {
  LidarFrontendOptions o;
  o.map_from_optimized = true;
  Harness h{o};
  auto window_at = [](std::vector<double> seconds, const core::SE3& shift_last) {
    std::vector<core::NavState> w;
    for (const double t : seconds) {
      core::NavState s;
      s.stamp_ns = static_cast<core::Timestamp>(std::llround(t * 1e9));
      s.T_world_body = TruthBodyAt(t);
      w.push_back(s);
    }
    w.back().T_world_body = shift_last * w.back().T_world_body;
    return w;
  };
  for (int k = 0; k < 3; ++k) h.Feed(ScanAt(k));
  // A non-finite optimized pose: ignored.
  core::SE3 bad;
  bad.translation.x() = std::nan("");
  h.frontend.OnOptimized(window_at({0.0, 0.1}, bad), h.ctx);
  EXPECT_EQ(h.frontend.Diagnostics().Has("map_revisions"), false);
  // The window agrees with the LiDAR except keyframe 0.1 s, moved 0.2 m (world x).
  const core::SE3 shift(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.2, 0.0, 0.0));
  h.frontend.OnOptimized(window_at({0.0, 0.1}, shift), h.ctx);
  EXPECT_EQ(h.frontend.Diagnostics().at("map_revisions"), 1.0);
  h.Finish();
  ASSERT_EQ(h.ctx.relative.size(), 2u);
  // 0.1 -> 0.2 s: from the optimized pose at 0.1 s to scan 0.2 s, registered against the
  // re-placed map, where chunk 0 (unmoved, the first scan's) dominates: measured 4.4 mm from
  // optimized(0.1)^-1 * truth(0.2), 204 mm from the true relative pose.
  const core::RelativePoseConstraint& c = h.ctx.relative.back();
  ASSERT_EQ(c.from_ns, kTenHz);
  const core::SE3 truth = TruthBodyAt(0.1).Inverse() * TruthBodyAt(0.2);
  const core::SE3 optimized_from = shift * TruthBodyAt(0.1);
  const double err_if_unrevised = TranslationError(c.T_from_to, truth);
  const double err_if_revised =
      TranslationError(c.T_from_to, optimized_from.Inverse() * TruthBodyAt(0.2));
  std::cout << "relative 0.1 -> 0.2 s: " << 1000 * err_if_unrevised << " mm from the truth, "
            << 1000 * err_if_revised << " mm from the optimized pose to the true 0.2 s pose\n";
  EXPECT_TRUE(c.T_from_to.translation.allFinite());
  EXPECT_GT(err_if_unrevised, 0.05);  // it did start from the moved pose
  EXPECT_LT(err_if_revised, 0.03);
}

TEST(LidarFrontend, WithoutPerPointTimeItFallsBackWithAWarning) {
  auto logger = std::make_shared<core::MemoryLogger>();
  LidarFrontend frontend(LidarOdometryOptions{}, LidarFrontendOptions{}, BodyLidar(), logger);
  FakeContext ctx;
  for (int k = 0; k < 3; ++k) {
    frontend.Consume(ScanAt(k, /*timed=*/false), ctx);
    EXPECT_EQ(ctx.frames.size(), static_cast<std::size_t>(k + 1)) << "not held";
    EXPECT_EQ(ctx.proposals.back(), k * kTenHz);
  }
  EXPECT_TRUE(logger->Contains("no per-point time", core::LogLevel::kWarning));
  EXPECT_EQ(frontend.Diagnostics().Has("imu_deskewed"), false);
  for (const auto& [stamp, T] : ctx.frames) EXPECT_TRUE(T.translation.allFinite());
}

TEST(LidarFrontend, ASweepLongerThanTheLimitIsNotHeld) {
  Harness h{LidarFrontendOptions{}};
  for (int k = 0; k < 2; ++k) {
    auto scan = std::make_shared<core::LidarScan>(
        *std::get<std::shared_ptr<const core::LidarScan>>(ScanAt(k)));
    for (auto& p : scan->points) p.time_offset_ns *= 8;  // a 0.8 s "sweep" (bad time field)
    h.Feed(std::shared_ptr<const core::LidarScan>(scan));
    EXPECT_EQ(h.ctx.frames.size(), static_cast<std::size_t>(k + 1)) << "not held";
  }
  EXPECT_TRUE(h.ctx.logger->Contains("imu_deskew_max_sweep_s", core::LogLevel::kWarning));
  EXPECT_EQ(h.frontend.Diagnostics().at("imu_deskew_long_sweeps"), 2.0);
  for (const auto& [stamp, T] : h.ctx.frames) EXPECT_TRUE(T.translation.allFinite());
}

TEST(LidarFrontend, BeforeTheImuRunsItKeepsTheOdometrysModel) {
  Harness h{LidarFrontendOptions{}};
  h.ctx.gravity_aligned = false;
  h.Feed(ScanAt(0));
  h.Feed(ScanAt(1));
  EXPECT_EQ(h.ctx.frames.size(), 2u);  // registered at once, not held
  EXPECT_EQ(h.frontend.Diagnostics().Has("imu_deskewed"), false);
}

TEST(LidarFrontend, ABrokenPropagationFallsBackWithAWarning) {
  // A propagation that is not finite over the sweep: the scan is deskewed with the odometry's
  // model, the run goes on, no NaN.
  FakeContext ctx;
  ctx.predict = [truth = ctx.predict](core::Timestamp stamp) {
    auto s = truth(stamp);
    if (stamp % kTenHz != 0) s->T_world_body.translation.x() = std::nan("");
    return s;
  };
  LidarFrontend frontend(LidarOdometryOptions{}, LidarFrontendOptions{}, BodyLidar(),
                         core::NullLogger());
  for (int k = 0; k < 3; ++k) frontend.Consume(ScanAt(k), ctx);
  frontend.Finish(ctx);
  ASSERT_EQ(ctx.frames.size(), 3u);
  for (const auto& [stamp, T] : ctx.frames) EXPECT_TRUE(T.translation.allFinite());
  EXPECT_TRUE(ctx.logger->Contains("no IMU propagation over the sweep"));
  EXPECT_EQ(frontend.Diagnostics().at("imu_deskew_unavailable"), 3.0);
}

// Loop closure in the background (lidar_frontend.loop_closure.background): a circle of 3 m in
// the courtyard, about 1.4 laps; the registration runs as a TBB task and its constraint goes
// out deliver_after_keyframes estimator keyframes after the task started. Against the same run
// on the scan's thread: the same closures, bit for bit, each handed out two to three keyframes
// later; the last one still running at the end of the data is handed out by Finish.
constexpr int kCircleScans = 73;
constexpr core::Timestamp kLastScan = (kCircleScans - 1) * kTenHz;
core::SE3 CircleLidarAt(double t) {
  const double yaw = 1.2 * t;
  return Pose(-8.0 + 3.0 * std::sin(yaw), 3.0 - 3.0 * std::cos(yaw), yaw * 180.0 / M_PI);
}

/// With `after_batch`, AfterBatch runs after Finish (the truth as the batch's estimates) and
/// its closures go there.
std::vector<core::RelativePoseConstraint> RunCircle(
    bool background, std::vector<core::Timestamp>* delivered_at,
    std::vector<core::RelativePoseConstraint>* after_batch = nullptr) {
  const auto lidar_at = CircleLidarAt;
  fieldslam::test::RecordingContext ctx;
  ctx.gravity_aligned = true;
  ctx.predict = [&](core::Timestamp stamp) {
    core::NavState st;
    st.stamp_ns = stamp;
    st.T_world_body = lidar_at(Seconds(stamp)) * BodyLidar().Inverse();
    return std::optional<core::NavState>(st);
  };
  LidarFrontendOptions o;
  o.loop_closure.enabled = true;
  o.loop_closure.min_age_s = 2.0;
  o.loop_closure.background = background;
  LidarFrontend frontend(LidarOdometryOptions{}, o, BodyLidar(), core::NullLogger());
  std::optional<core::Timestamp> last_keyframe;
  std::vector<core::RelativePoseConstraint> loops;
  const auto feed = [&](const core::Measurement* m) {
    if (m != nullptr) {
      frontend.Consume(*m, ctx);
    } else {
      frontend.Finish(ctx);
    }
    for (const core::Timestamp p : ctx.proposals) {
      if (last_keyframe && p <= *last_keyframe) continue;
      frontend.OnKeyframe(last_keyframe, p, ctx);
      last_keyframe = p;
    }
    ctx.proposals.clear();
    for (const auto& c : ctx.relative) {
      if (c.source != "lidar_loop") continue;
      loops.push_back(c);
      delivered_at->push_back(last_keyframe.value_or(0));
    }
    ctx.relative.clear();
  };
  for (int k = 0; k < kCircleScans; ++k) {
    const double t0 = 0.1 * k;
    core::LidarScan scan = testing::SimulateScanAlong(
        testing::Courtyard(), [&](double t) { return lidar_at(t0 + t); }, {}, k * kTenHz);
    const core::Measurement m = std::make_shared<const core::LidarScan>(std::move(scan));
    feed(&m);
    // The last scan's sweep gets no IMU samples: it is registered (and its closure, if any,
    // started) at Finish.
    for (core::Timestamp t = kImuPeriod; t < kTenHz && k + 1 < kCircleScans; t += kImuPeriod) {
      const core::Measurement imu = ImuAt(k * kTenHz + t);
      feed(&imu);
    }
  }
  feed(nullptr);
  EXPECT_EQ(frontend.Diagnostics().at("loop_attempts"), static_cast<double>(loops.size()));
  if (after_batch != nullptr) {
    frontend.AfterBatch(ctx);
    for (const auto& c : ctx.relative)
      if (c.source == "lidar_loop") after_batch->push_back(c);
    ctx.relative.clear();
    frontend.AfterBatch(ctx);
    EXPECT_TRUE(ctx.relative.empty()) << "one pass by default";
    EXPECT_EQ(frontend.Diagnostics().at("loop_batch_closures"),
              static_cast<double>(after_batch->size()));
  }
  return loops;
}

TEST(LidarFrontend, ABackgroundLoopClosureIsTheSameClosureAFixedNumberOfKeyframesLater) {
  std::vector<core::Timestamp> at_here, at_worker;
  const auto here = RunCircle(false, &at_here);
  const auto worker = RunCircle(true, &at_worker);
  ASSERT_GE(here.size(), 3u);
  ASSERT_EQ(worker.size(), here.size());
  for (std::size_t i = 0; i < here.size(); ++i) {
    EXPECT_EQ(worker[i].from_ns, here[i].from_ns);
    EXPECT_EQ(worker[i].to_ns, here[i].to_ns);
    EXPECT_EQ(worker[i].T_from_to.translation, here[i].T_from_to.translation);
    EXPECT_EQ(worker[i].T_from_to.rotation.coeffs(), here[i].T_from_to.rotation.coeffs());
    EXPECT_EQ(worker[i].information, here[i].information);
    // On the scan's thread with its keyframe's relative pose (handed out once the next
    // keyframe came); in the background deliver_after_keyframes estimator keyframes after the
    // task started (one keyframe a scan here; the task starts between two of them), or by
    // Finish when the data end before.
    EXPECT_EQ(at_here[i], here[i].to_ns + kTenHz);
    const core::Timestamp n = LoopClosureOptions{}.deliver_after_keyframes;
    EXPECT_GE(at_worker[i], std::min(at_here[i] + (n - 1) * kTenHz, kLastScan));
    EXPECT_LE(at_worker[i], std::min(at_here[i] + n * kTenHz, kLastScan));
  }
  EXPECT_EQ(at_worker.back(), kLastScan) << "the last closure should still run at the end";
  // The estimates are the truth here: the closures agree with it.
  for (const auto& c : here) {
    const core::SE3 truth = (CircleLidarAt(Seconds(c.from_ns)) * BodyLidar().Inverse()).Inverse() *
                            (CircleLidarAt(Seconds(c.to_ns)) * BodyLidar().Inverse());
    EXPECT_LT(TranslationError(c.T_from_to, truth), 0.02);
    EXPECT_LT(RotationErrorDeg(c.T_from_to, truth), 0.1);
  }
}

TEST(LidarFrontend, AfterTheBatchTheKeyframesNotClosedYetAreClosedFromItsEstimates) {
  // After the final batch the frontend searches again at every stored keyframe that has no
  // closure yet (one a min_interval_s), from the batch's estimates (the truth here), and
  // registers them in parallel: the new closures skip the keyframes closed online, agree with
  // the truth, and a second call (batch_passes 1) finds nothing.
  std::vector<core::Timestamp> at;
  std::vector<core::RelativePoseConstraint> batch;
  const auto online = RunCircle(true, &at, &batch);
  ASSERT_GE(online.size(), 3u);
  ASSERT_GE(batch.size(), 1u);
  std::set<core::Timestamp> closed;
  for (const auto& c : online) closed.insert(c.to_ns);
  core::Timestamp previous = 0;
  for (const auto& c : batch) {
    EXPECT_EQ(closed.count(c.to_ns), 0u) << "keyframe " << c.to_ns << " was closed online";
    EXPECT_GE(Seconds(c.to_ns) - Seconds(previous), LoopClosureOptions{}.min_interval_s - 1e-9)
        << "rate limit";
    previous = c.to_ns;
    EXPECT_TRUE(c.loop_closure);
    const core::SE3 truth = (CircleLidarAt(Seconds(c.from_ns)) * BodyLidar().Inverse()).Inverse() *
                            (CircleLidarAt(Seconds(c.to_ns)) * BodyLidar().Inverse());
    EXPECT_LT(TranslationError(c.T_from_to, truth), 0.02);
    EXPECT_LT(RotationErrorDeg(c.T_from_to, truth), 0.1);
  }
}

}  // namespace
}  // namespace fieldslam::frontends::lidar

namespace fieldslam::frontends::lidar {
namespace {

// The mappers' channel: with data wanted, every registered scan is handed with the motion it
// was deskewed with; its returns deskewed by that motion into the body frame (core::BodyPoints)
// and placed with the body pose at the stamp land where they were measured (the ideal IMU
// here), within the deskew's sampling error.
TEST(LidarFrontend, HandsEachScansDeskewedReturnsInTheBodyFrameWhenAsked) {
  Harness quiet{LidarFrontendOptions{}};
  for (int k = 0; k < 3; ++k) quiet.Feed(ScanAt(k));
  EXPECT_TRUE(quiet.ctx.data.empty());  // nobody asked

  Harness h{LidarFrontendOptions{}};
  h.ctx.wants_data = true;
  std::vector<core::Measurement> scans;
  for (int k = 0; k < 4; ++k) {
    scans.push_back(ScanAt(k));
    h.Feed(scans.back());
  }
  h.Finish();
  ASSERT_EQ(h.ctx.data.size(), 4u);
  for (std::size_t k = 0; k < h.ctx.data.size(); ++k) {
    const core::KeyframeData& d = h.ctx.data[k];
    const auto& scan = *std::get<std::shared_ptr<const core::LidarScan>>(scans[k]);
    EXPECT_EQ(d.stamp_ns, scan.stamp_ns);
    EXPECT_EQ(d.source, "lidar");
    EXPECT_EQ(d.scan.get(), &scan);  // shared, not copied
    EXPECT_FALSE(d.sweep_knots.empty());
    const std::vector<Eigen::Vector3f> body = core::BodyPoints(d);
    ASSERT_EQ(body.size(), scan.points.size());
    // Where each return was measured, in the world.
    std::vector<Eigen::Vector3d> truth;
    for (const auto& p : scan.points)
      truth.push_back(TruthLidarAt(0.1 * static_cast<double>(k) + 1e-9 * p.time_offset_ns) *
                      p.position.cast<double>());
    const core::SE3 T_world_body = TruthBodyAt(Seconds(d.stamp_ns));
    double worst = 0.0;
    for (std::size_t i = 0; i < body.size(); ++i)  // return by return, in the scan's order
      worst = std::max(worst, (T_world_body * body[i].cast<double>() - truth[i]).norm());
    EXPECT_LT(worst, 0.01) << "scan " << k;
  }
}

}  // namespace
}  // namespace fieldslam::frontends::lidar
