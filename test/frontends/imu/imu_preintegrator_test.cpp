#include "frontends/imu/imu_preintegrator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/logger.hpp"
#include "test/support/imu_simulator.hpp"

namespace fieldslam::frontends::imu {
namespace {

Eigen::Matrix<double, 9, 1> ErrorOf(const core::PreintegratedImu& m, const test::TrueDeltas& t) {
  Eigen::Matrix<double, 9, 1> e;
  e << core::LogSO3(t.rotation.conjugate() * m.delta_rotation), m.delta_velocity - t.velocity,
      m.delta_position - t.position;
  return e;
}

ImuOptions NoisyOptions() {
  ImuOptions o;
  o.gyro_noise_density = 2e-3;
  o.accel_noise_density = 2e-2;
  return o;
}

test::ImuSimOptions SimOptions() {
  test::ImuSimOptions s;
  s.duration_s = 1.0;
  s.bias.gyro = Eigen::Vector3d(0.01, -0.02, 0.015);
  s.bias.accel = Eigen::Vector3d(0.1, -0.05, 0.08);
  return s;
}

TEST(ImuPreintegrator, NoiseFreeDeltasMatchTheTruth) {
  const test::ImuSimulation sim = test::SimulateImu(SimOptions());
  const core::NavState& a = sim.truth.front();
  const core::NavState& b = sim.truth.back();
  const core::PreintegratedImu m = Preintegrate(
      sim.samples, a.stamp_ns, b.stamp_ns, core::ImuBias{a.gyro_bias, a.accel_bias}, ImuOptions{});
  EXPECT_EQ(m.num_samples, 200);
  EXPECT_DOUBLE_EQ(m.dt_s, 1.0);
  const Eigen::Matrix<double, 9, 1> e = ErrorOf(m, test::DeltasBetween(a, b, m.gravity_world));
  // Only the discretization of 200 Hz samples remains.
  EXPECT_LT(e.head<3>().norm(), 1e-5);
  EXPECT_LT(e.segment<3>(3).norm(), 1e-4);
  EXPECT_LT(e.tail<3>().norm(), 1e-4);
  // The predicted state is the truth.
  const core::NavState predicted = m.Predict(a);
  EXPECT_LT((predicted.T_world_body.translation - b.T_world_body.translation).norm(), 1e-4);
  EXPECT_LT((predicted.v_world - b.v_world).norm(), 1e-4);
}

TEST(ImuPreintegrator, NoisyDeltasMatchTheTruthToTheNoiseLevel) {
  // Monte Carlo: the errors are distributed as the propagated covariance says (NEES ~ 9).
  const ImuOptions options = NoisyOptions();
  double nees_sum = 0.0;
  const int runs = 200;
  for (int run = 0; run < runs; ++run) {
    test::ImuSimOptions s = SimOptions();
    s.gyro_noise_density = options.gyro_noise_density;
    s.accel_noise_density = options.accel_noise_density;
    s.seed = static_cast<std::uint32_t>(100 + run);
    const test::ImuSimulation sim = test::SimulateImu(s);
    const core::NavState& a = sim.truth.front();
    const core::NavState& b = sim.truth.back();
    const core::PreintegratedImu m = Preintegrate(
        sim.samples, a.stamp_ns, b.stamp_ns, core::ImuBias{a.gyro_bias, a.accel_bias}, options);
    const Eigen::Matrix<double, 9, 1> e = ErrorOf(m, test::DeltasBetween(a, b, m.gravity_world));
    const Eigen::Matrix<double, 9, 9> cov = m.covariance.topLeftCorner<9, 9>();
    nees_sum += e.dot(cov.ldlt().solve(e));
  }
  const double mean_nees = nees_sum / runs;
  std::printf("[ sim ] mean NEES over %d runs (9 dof): %.2f\n", runs, mean_nees);
  EXPECT_GT(mean_nees, 7.0);  // chi2(9) mean 9; std of the mean over 200 runs ~0.3
  EXPECT_LT(mean_nees, 11.0);
}

TEST(ImuPreintegrator, FirstOrderBiasCorrectionMatchesReintegration) {
  const test::ImuSimulation sim = test::SimulateImu(SimOptions());
  const core::NavState& a = sim.truth.front();
  const core::ImuBias bias_lin{a.gyro_bias, a.accel_bias};
  ImuPreintegrator preintegrator(ImuOptions{});
  preintegrator.Reset(a.stamp_ns, bias_lin);
  for (const auto& s : sim.samples) preintegrator.Integrate(s);
  const core::PreintegratedImu m = preintegrator.result();

  for (const double scale : {1.0, 0.1}) {
    const core::ImuBias moved{bias_lin.gyro + scale * Eigen::Vector3d(3e-3, -2e-3, 4e-3),
                              bias_lin.accel + scale * Eigen::Vector3d(0.05, 0.03, -0.04)};
    ImuPreintegrator again = preintegrator;
    again.Reintegrate(moved);
    const core::PreintegratedImu& r = again.result();
    // The change itself and the first-order prediction's remaining error.
    const double dv_change = (r.delta_velocity - m.delta_velocity).norm();
    const double dp_change = (r.delta_position - m.delta_position).norm();
    const double dR_change = core::AngleOf(r.delta_rotation.conjugate() * m.delta_rotation);
    const double dv_error = (m.CorrectedDeltaVelocity(moved) - r.delta_velocity).norm();
    const double dp_error = (m.CorrectedDeltaPosition(moved) - r.delta_position).norm();
    const double dR_error =
        core::AngleOf(m.CorrectedDeltaRotation(moved.gyro).conjugate() * r.delta_rotation);
    EXPECT_LT(dv_error, 1e-2 * dv_change) << "scale " << scale;
    EXPECT_LT(dp_error, 1e-2 * dp_change) << "scale " << scale;
    EXPECT_LT(dR_error, 1e-2 * dR_change) << "scale " << scale;
    // Second order in the bias change: a tenth of the change leaves a hundredth of the error.
    EXPECT_LT(dv_error, 3e-4 * scale * scale);
    std::printf(
        "[ sim ] bias change x%.1f: dv change %.3g m/s, first-order error %.3g m/s; "
        "dp change %.3g m, error %.3g m; dR change %.3g rad, error %.3g rad\n",
        scale, dv_change, dv_error, dp_change, dp_error, dR_change, dR_error);
  }
}

TEST(ImuPreintegrator, ReintegratesOnlyBeyondTheThresholds) {
  ImuOptions options;
  options.reintegration_gyro_bias_threshold = 0.01;
  options.reintegration_accel_bias_threshold = 0.1;
  const test::ImuSimulation sim = test::SimulateImu(SimOptions());
  ImuPreintegrator p(options);
  p.Reset(sim.truth.front().stamp_ns, core::ImuBias{});
  for (const auto& s : sim.samples) p.Integrate(s);
  core::ImuBias near{Eigen::Vector3d(0.005, 0, 0), Eigen::Vector3d(0.05, 0, 0)};
  core::ImuBias far_g{Eigen::Vector3d(0.02, 0, 0), Eigen::Vector3d::Zero()};
  core::ImuBias far_a{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0.2, 0)};
  EXPECT_FALSE(p.NeedsReintegration(near));
  EXPECT_TRUE(p.NeedsReintegration(far_g));
  EXPECT_TRUE(p.NeedsReintegration(far_a));
  // Re-integration at a bias equals integrating afresh at it.
  p.Reintegrate(far_g);
  const core::PreintegratedImu fresh = Preintegrate(sim.samples, sim.truth.front().stamp_ns,
                                                    sim.truth.back().stamp_ns, far_g, options);
  EXPECT_TRUE(p.result().delta_velocity.isApprox(fresh.delta_velocity, 1e-12));
  EXPECT_TRUE(p.result().covariance.isApprox(fresh.covariance, 1e-12));
  EXPECT_TRUE(p.result().J_dp_bg.isApprox(fresh.J_dp_bg, 1e-12));
  EXPECT_DOUBLE_EQ(p.result().dt_s, fresh.dt_s);
  EXPECT_FALSE(p.NeedsReintegration(far_g));
  EXPECT_FALSE(p.ReintegrateIfNeeded(
      core::ImuBias{far_g.gyro + Eigen::Vector3d(0.002, 0, 0), Eigen::Vector3d::Zero()}));
  EXPECT_TRUE(p.ReintegrateIfNeeded(far_a));
  EXPECT_EQ(p.result().bias_lin.accel, far_a.accel);
}

TEST(ImuPreintegrator, KeyframesBetweenSamplesComposeToTheWholeInterval) {
  const test::ImuSimulation sim = test::SimulateImu(SimOptions());
  const core::Timestamp t0 = sim.truth.front().stamp_ns;
  const core::Timestamp t2 = sim.truth.back().stamp_ns;
  const core::Timestamp t1 = t0 + 412'345'678;  // between two samples
  const core::ImuBias bias{sim.truth.front().gyro_bias, sim.truth.front().accel_bias};
  const ImuOptions options;
  const core::PreintegratedImu whole = Preintegrate(sim.samples, t0, t2, bias, options);

  ImuPreintegrator p(options);
  p.Reset(t0, bias);
  std::size_t k = 0;
  for (; k < sim.samples.size() && sim.samples[k].stamp_ns <= t1; ++k) p.Integrate(sim.samples[k]);
  p.IntegrateTo(t1);
  const core::PreintegratedImu first = p.result();
  p.Reset(t1, bias);
  for (; k < sim.samples.size(); ++k) p.Integrate(sim.samples[k]);
  const core::PreintegratedImu second = p.result();
  EXPECT_EQ(first.end_ns, t1);
  EXPECT_EQ(second.start_ns, t1);
  EXPECT_NEAR(first.dt_s + second.dt_s, whole.dt_s, 1e-12);

  // dR = dR1 dR2, dv = dv1 + dR1 dv2, dp = dp1 + dv1 dt2 + dR1 dp2. The split interval holds the
  // last sample across t1 instead of interpolating, so agreement is to the sample step.
  const Eigen::Quaterniond dR = first.delta_rotation * second.delta_rotation;
  const Eigen::Vector3d dv = first.delta_velocity + first.delta_rotation * second.delta_velocity;
  const Eigen::Vector3d dp = first.delta_position + first.delta_velocity * second.dt_s +
                             first.delta_rotation * second.delta_position;
  EXPECT_LT(core::AngleOf(dR.conjugate() * whole.delta_rotation), 1e-4);
  EXPECT_LT((dv - whole.delta_velocity).norm(), 2e-3);
  EXPECT_LT((dp - whole.delta_position).norm(), 2e-3);
}

TEST(ImuPreintegrator, ResultUntilAnEarlierStampIsThatIntervalNotTheNewest) {
  // A prediction asked for at a stamp the interval has already passed (a frame asks for the
  // state at the previous frame) must integrate up to that stamp, not to the newest sample.
  const test::ImuSimulation sim = test::SimulateImu(SimOptions());
  const core::NavState& a = sim.truth.front();
  const core::ImuBias bias{a.gyro_bias, a.accel_bias};
  const ImuOptions options;
  ImuPreintegrator p(options);
  p.Reset(a.stamp_ns, bias);
  for (const core::ImuSample& s : sim.samples) p.Integrate(s);
  const core::PreintegratedImu all = p.result();
  for (const core::NavState& truth : {sim.truth[50], sim.truth[120]}) {
    const core::PreintegratedImu until = p.ResultUntil(truth.stamp_ns);
    EXPECT_EQ(until.end_ns, truth.stamp_ns);
    const core::PreintegratedImu direct =
        Preintegrate(sim.samples, a.stamp_ns, truth.stamp_ns, bias, options);
    EXPECT_NEAR(until.dt_s, direct.dt_s, 1e-9);
    EXPECT_LT((until.delta_position - direct.delta_position).norm(), 1e-9);
    EXPECT_LT((until.delta_velocity - direct.delta_velocity).norm(), 1e-9);
    EXPECT_LT(core::AngleOf(until.delta_rotation.conjugate() * direct.delta_rotation), 1e-9);
    // The predicted state is the truth at that stamp (not at the end of the interval).
    const core::NavState predicted = until.Predict(a);
    EXPECT_LT((predicted.T_world_body.translation - truth.T_world_body.translation).norm(), 1e-4);
    EXPECT_GT((predicted.T_world_body.translation - all.Predict(a).T_world_body.translation).norm(),
              1e-3);
  }
  // Between two samples: the spanning step is split.
  const core::Timestamp mid = sim.samples[80].stamp_ns + 2'000'000;
  const core::PreintegratedImu split = p.ResultUntil(mid);
  EXPECT_EQ(split.end_ns, mid);
  EXPECT_NEAR(split.dt_s, core::ToSeconds(mid - a.stamp_ns), 1e-9);
  // Before the start: the empty interval; after the end: extended by holding the last sample.
  EXPECT_EQ(p.ResultUntil(a.stamp_ns - 1000).dt_s, 0.0);
  EXPECT_EQ(p.ResultUntil(all.end_ns + 5'000'000).end_ns, all.end_ns + 5'000'000);
  EXPECT_EQ(p.result().end_ns, all.end_ns);  // the interval itself is unchanged
}

TEST(ImuPreintegrator, BadSamplesAreSkippedWithAReasonAndNeverNaN) {
  auto logger = std::make_shared<core::MemoryLogger>();
  const test::ImuSimulation sim = test::SimulateImu(SimOptions());
  ImuPreintegrator p(ImuOptions{}, logger);
  p.Reset(sim.truth.front().stamp_ns, core::ImuBias{});
  int non_finite = 0, non_increasing = 0, gaps = 0;
  for (std::size_t k = 0; k < sim.samples.size(); ++k) {
    if (k >= 100 && k < 130) continue;  // a 0.155 s dropout
    core::ImuSample s = sim.samples[k];
    if (k == 20) s.gyro.x() = std::numeric_limits<double>::quiet_NaN();
    if (k == 40) s.accel.z() = std::numeric_limits<double>::infinity();
    const SampleStatus status = p.Integrate(s);
    if (status == SampleStatus::kSkippedNonFinite) ++non_finite;
    if (status == SampleStatus::kGapBridged) ++gaps;
    if (k == 60) {  // the same sample again, then an older one
      if (p.Integrate(s) == SampleStatus::kSkippedNonIncreasing) ++non_increasing;
      if (p.Integrate(sim.samples[k - 5]) == SampleStatus::kSkippedNonIncreasing) ++non_increasing;
    }
  }
  EXPECT_EQ(non_finite, 2);
  EXPECT_EQ(non_increasing, 2);
  EXPECT_EQ(gaps, 1);
  const core::PreintegratedImu& m = p.result();
  EXPECT_EQ(m.num_skipped, 4);
  EXPECT_EQ(m.num_gaps, 1);
  EXPECT_TRUE(m.delta_velocity.allFinite());
  EXPECT_TRUE(m.delta_position.allFinite());
  EXPECT_TRUE(m.delta_rotation.coeffs().allFinite());
  EXPECT_TRUE(m.covariance.allFinite());
  EXPECT_TRUE(logger->Contains("non-finite", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains("not after the previous sample", core::LogLevel::kWarning));
  EXPECT_TRUE(logger->Contains("gap", core::LogLevel::kWarning));
  EXPECT_STREQ(ToString(SampleStatus::kGapBridged), "gap_bridged");
}

TEST(ImuPreintegrator, OptionsLoadFromYamlWithTheirFieldNames) {
  const ImuOptions o = core::LoadConfigDefaults<ImuOptions>(
      {{"gyro_noise_density", "1e-3"}, {"max_sample_gap_s", "0.1"}});
  EXPECT_DOUBLE_EQ(o.gyro_noise_density, 1e-3);
  EXPECT_DOUBLE_EQ(o.max_sample_gap_s, 0.1);
  EXPECT_THROW(core::LoadConfigDefaults<ImuOptions>({{"gravity_magnitude", "3.0"}}), core::Error);
}

}  // namespace
}  // namespace fieldslam::frontends::imu
