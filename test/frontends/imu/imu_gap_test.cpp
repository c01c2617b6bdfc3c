// IMU gaps in the frontend and the preintegrator: a gap longer than imu.max_gap_s ends the IMU
// interval (the keyframes across it get the gap motion prior, prediction stops, preintegration
// restarts after it); every interval handed over has a positive-definite covariance (what the
// IMU factor's Cholesky factor needs: one long held step used to have rank 6 of 9); stamps that
// go back warn once per run.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <memory>
#include <string>
#include <vector>

#include "frontends/imu/imu_frontend.hpp"
#include "frontends/imu/imu_gap_prior.hpp"
#include "frontends/imu/imu_preintegrator.hpp"
#include "test/support/recording_context.hpp"

namespace fieldslam::frontends::imu {
namespace {

constexpr double kRate = 200.0;

/// A RecordingContext that also keeps the IMU intervals.
class ImuRecordingContext : public fieldslam::test::RecordingContext {
 public:
  std::vector<core::PreintegratedImu> intervals;
  void Add(const core::GraphConstraint& c) override {
    if (const auto* imu = std::get_if<core::ImuConstraint>(&c))
      intervals.push_back(imu->preintegrated);
    RecordingContext::Add(c);
  }
};

core::ImuSample Still(double t_s) {
  core::ImuSample s;
  s.stamp_ns = core::FromSeconds(100.0 + t_s);
  s.gyro = Eigen::Vector3d(0.001, -0.002, 0.003);
  s.accel = Eigen::Vector3d(0.0, 0.0, 9.81);
  return s;
}

bool PositiveDefinite(const core::PreintegratedImu& m) {
  return Eigen::LLT<core::PreintegratedImu::Matrix15d>(m.covariance).info() == Eigen::Success;
}

TEST(ImuPreintegrator, AHeldSampleOverALongIntervalHasAPositiveDefiniteCovariance) {
  // One sample, then the keyframe 1 s later: before, one 1 s step (rank 6 of 9).
  ImuPreintegrator p(ImuOptions{});
  p.Reset(Still(0.0).stamp_ns, core::ImuBias{});
  p.Integrate(Still(0.0));
  p.IntegrateTo(Still(1.0).stamp_ns);
  EXPECT_NEAR(p.result().dt_s, 1.0, 1e-12);
  EXPECT_EQ(p.steps().size(), 100u);  // split into 10 ms steps
  EXPECT_TRUE(PositiveDefinite(p.result()));
  // The deltas of a held input are unchanged by the split (a slow turn tilts them by 1e-5).
  EXPECT_NEAR(p.result().delta_velocity.z(), 9.81, 1e-4);
}

TEST(GapMotionPrior, IsConstantVelocityWithAPositiveDefiniteCovarianceAndTightTilt) {
  ImuOptions o;
  const core::ImuBias bias{Eigen::Vector3d(0.01, 0.0, 0.0), Eigen::Vector3d(0.0, 0.1, 0.0)};
  const core::PreintegratedImu m =
      GapMotionPrior(0, core::FromSeconds(2.0), Eigen::Quaterniond::Identity(), bias, o);
  EXPECT_TRUE(PositiveDefinite(m));
  EXPECT_NEAR(m.delta_velocity.z(), 9.81 * 2.0, 1e-12);  // R_i^T g_up T: v_j = v_i
  EXPECT_NEAR(m.delta_position.z(), 0.5 * 9.81 * 4.0, 1e-12);
  EXPECT_TRUE(m.J_dv_ba.isZero());
  EXPECT_NEAR(m.covariance(2, 2), 0.3 * 0.3 * 2.0, 1e-12);    // yaw (body z up)
  EXPECT_NEAR(m.covariance(0, 0), 0.02 * 0.02 * 2.0, 1e-12);  // tilt
  EXPECT_NEAR(m.covariance(12, 12), o.accel_random_walk * o.accel_random_walk * 2.0, 1e-15);
}

TEST(ImuFrontend, AGapLongerThanMaxGapEndsTheIntervalAndPreintegrationRestartsAfterIt) {
  ImuFrontend frontend(ImuOptions{});
  ImuRecordingContext ctx;
  // 0-2 s still, nothing from 2 to 3.5 s, samples again to 5 s; keyframes every 0.1 s from
  // 1.5 s (the LiDAR keeps making them through the gap).
  std::optional<core::Timestamp> previous;
  const auto keyframe = [&](double t) {
    frontend.OnKeyframe(previous, Still(t).stamp_ns, ctx);
    previous = Still(t).stamp_ns;
  };
  double next_keyframe = 1.5;
  bool predicted_in_gap = false;
  for (int k = 0; k <= static_cast<int>(5.0 * kRate); ++k) {
    const double t = k / kRate;
    while (next_keyframe <= t + 1e-9) {
      if (next_keyframe > 2.6 && next_keyframe < 3.4) {
        core::NavState from;
        from.stamp_ns = *previous;
        predicted_in_gap =
            predicted_in_gap || frontend.Propagate(from, Still(next_keyframe).stamp_ns);
      }
      keyframe(next_keyframe);
      next_keyframe += 0.1;
    }
    if (t > 2.0 && t < 3.5) continue;
    frontend.Consume(Still(t), ctx);
  }
  ASSERT_FALSE(ctx.intervals.empty());
  int gap_priors = 0;
  for (const auto& m : ctx.intervals) {
    EXPECT_TRUE(PositiveDefinite(m)) << core::FormatSeconds(m.start_ns);
    if (m.num_gaps > 0 && m.J_dv_ba.isZero()) ++gap_priors;
    // No interval preintegrates samples across the gap.
    EXPECT_FALSE(m.start_ns < Still(2.0).stamp_ns && m.end_ns > Still(3.5).stamp_ns);
  }
  EXPECT_GE(gap_priors, 8);  // the keyframes from 2.5 s (0.5 s into the gap) to 3.5 s
  EXPECT_FALSE(predicted_in_gap);
  const core::Counters c = frontend.Diagnostics();
  EXPECT_EQ(c.at("gaps_ended"), 1.0);
  EXPECT_EQ(c.at("restarts"), 1.0);
  EXPECT_TRUE(ctx.logger->Contains("imu.max_gap_s", core::LogLevel::kWarning));
  // After the restart the intervals are preintegrated again: 0.1 s of samples each.
  const core::PreintegratedImu& last = ctx.intervals.back();
  EXPECT_EQ(last.num_gaps, 0);
  EXPECT_GE(last.num_samples, 19);
}

TEST(ImuFrontend, StampsGoingBackWarnOncePerRun) {
  ImuFrontend frontend(ImuOptions{});
  ImuRecordingContext ctx;
  for (int k = 0; k <= 400; ++k) frontend.Consume(Still(k / kRate), ctx);
  frontend.OnKeyframe(std::nullopt, Still(2.0).stamp_ns, ctx);
  for (int k = 0; k < 100; ++k) frontend.Consume(Still(1.0 + k / kRate), ctx);  // 1 s back
  for (int k = 1; k <= 100; ++k) frontend.Consume(Still(2.0 + k / kRate), ctx);
  int warnings = 0;
  for (const auto& r : ctx.logger->records())
    warnings += r.level >= core::LogLevel::kWarning ? 1 : 0;
  EXPECT_EQ(warnings, 2);  // the first backward sample, and the run's count when it ends
  EXPECT_EQ(frontend.Diagnostics().at("skipped"), 100.0);
}

}  // namespace
}  // namespace fieldslam::frontends::imu
