// Speed of the IMU path: preintegrating 1 s of 200 Hz samples (and re-integrating it at a new
// bias), and evaluating an IMU factor with and without its analytic Jacobians.
//   cmake -S . -B build-bench -G Ninja -DFIELDSLAM_BUILD_BENCH=ON && ninja -C build-bench imu_bench
//   build-bench/bench/imu/imu_bench

#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <vector>

#include "factors/imu_factor.hpp"
#include "factors/parameter_layout.hpp"
#include "frontends/imu/imu_preintegrator.hpp"

namespace {

using fieldslam::core::ImuBias;
using fieldslam::core::ImuSample;
using fieldslam::frontends::imu::ImuOptions;

// 1 s of 200 Hz samples of a rotating, accelerating body (201 samples: both ends).
std::vector<ImuSample> OneSecondAt200Hz() {
  std::vector<ImuSample> samples;
  for (int k = 0; k <= 200; ++k) {
    const double t = k * 0.005;
    ImuSample s;
    s.stamp_ns = 1'000'000'000 + static_cast<std::int64_t>(k) * 5'000'000;
    s.gyro = Eigen::Vector3d(0.3 * std::sin(1.1 * t), 0.2 * std::cos(0.7 * t), 0.5);
    s.accel = Eigen::Vector3d(0.5 * std::sin(2.0 * t), -0.3, 9.81 + 0.2 * std::cos(t));
    samples.push_back(s);
  }
  return samples;
}

const ImuBias kBias{Eigen::Vector3d(0.01, -0.02, 0.015), Eigen::Vector3d(0.1, -0.05, 0.08)};

void BM_Preintegrate1s200Hz(benchmark::State& state) {
  const std::vector<ImuSample> samples = OneSecondAt200Hz();
  const ImuOptions options;
  for (auto _ : state) {
    auto m = fieldslam::frontends::imu::Preintegrate(samples, samples.front().stamp_ns,
                                                     samples.back().stamp_ns, kBias, options);
    benchmark::DoNotOptimize(m);
  }
  state.SetItemsProcessed(state.iterations() * 200);  // integration steps
}
BENCHMARK(BM_Preintegrate1s200Hz);

void BM_Reintegrate1s200Hz(benchmark::State& state) {
  const std::vector<ImuSample> samples = OneSecondAt200Hz();
  fieldslam::frontends::imu::ImuPreintegrator p{ImuOptions{}};
  p.Reset(samples.front().stamp_ns, kBias);
  for (const auto& s : samples) p.Integrate(s);
  for (auto _ : state) {
    p.Reintegrate(kBias);
    benchmark::DoNotOptimize(p.result());
  }
  state.SetItemsProcessed(state.iterations() * 200);
}
BENCHMARK(BM_Reintegrate1s200Hz);

struct FactorFixture {
  FactorFixture() {
    const std::vector<ImuSample> samples = OneSecondAt200Hz();
    ImuOptions options;
    const auto m = fieldslam::frontends::imu::Preintegrate(samples, samples.front().stamp_ns,
                                                           samples.back().stamp_ns, kBias, options);
    factor = std::make_unique<fieldslam::factors::ImuFactor>(m);
    fieldslam::core::NavState i;
    i.gyro_bias = kBias.gyro;
    i.accel_bias = kBias.accel;
    i.v_world = Eigen::Vector3d(1.0, 0.5, 0.0);
    const fieldslam::core::NavState j = m.Predict(i);
    fieldslam::factors::PackPose(i.T_world_body, pose_i.data());
    fieldslam::factors::PackPose(j.T_world_body, pose_j.data());
    fieldslam::factors::PackSpeedBias(i, sb_i.data());
    fieldslam::factors::PackSpeedBias(j, sb_j.data());
    pose_j[0] += 0.01;  // off the optimum
  }
  std::unique_ptr<fieldslam::factors::ImuFactor> factor;
  std::array<double, 7> pose_i{}, pose_j{};
  std::array<double, 9> sb_i{}, sb_j{};
};

void BM_ImuFactorEvaluateWithJacobians(benchmark::State& state) {
  FactorFixture f;
  const double* params[] = {f.pose_i.data(), f.sb_i.data(), f.pose_j.data(), f.sb_j.data()};
  std::array<double, 15> r;
  std::array<double, 15 * 7> J0, J2;
  std::array<double, 15 * 9> J1, J3;
  double* jacobians[] = {J0.data(), J1.data(), J2.data(), J3.data()};
  for (auto _ : state) {
    f.factor->Evaluate(params, r.data(), jacobians);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(J3);
  }
}
BENCHMARK(BM_ImuFactorEvaluateWithJacobians);

void BM_ImuFactorEvaluateResidualOnly(benchmark::State& state) {
  FactorFixture f;
  const double* params[] = {f.pose_i.data(), f.sb_i.data(), f.pose_j.data(), f.sb_j.data()};
  std::array<double, 15> r;
  for (auto _ : state) {
    f.factor->Evaluate(params, r.data(), nullptr);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_ImuFactorEvaluateResidualOnly);

}  // namespace

BENCHMARK_MAIN();
