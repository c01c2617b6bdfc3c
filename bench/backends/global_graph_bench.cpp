// Wall and CPU time of one global solve (backends/global_graph.hpp: GlobalGraph::Solve, Ceres
// sparse normal Cholesky, 1 thread) on pose graphs of 1,000 and 10,000 keyframes, and what
// preparing its job costs the estimator's thread (GraphState::CopyForSolve plus copying the
// archive).
//
// The graph: keyframes 1 m apart on laps of 400 m (a wavy circle whose radius and height change
// from lap to lap), a LiDAR-registration-like relative pose between consecutive keyframes
// (1 cm / 0.1 deg sigmas, measurements drawn with that noise), the gauge prior on the first, and
// from the second lap on a loop closure every 100 keyframes to the same place on an earlier lap
// (same sigmas, the estimator's robust loop loss). The start values are what the window would
// hold: the measured odometry chained from the first keyframe, re-anchored at each closure on
// the earlier pass's value (as the window's anchored closures do), so the first lap's drift is
// inherited by the later ones and every closure leaves a seam.
// With --imu, a 200 Hz IMU (noise at the ImuOptions densities, constant biases) along the same
// path at 2.5 m/s adds a preintegrated IMU factor between consecutive keyframes and speed-bias
// blocks, with the gauge of an IMU run (loose tilt, speed and bias priors).
//
// Usage: bench_global_graph [--imu] [--reps N] [keyframes ...]   (default: 1000 10000)
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "backends/factor_builder.hpp"
#include "backends/global_graph.hpp"
#include "bench/backends/lap_path.hpp"
#include "core/se3.hpp"
#include "core/units.hpp"
#include "frontends/imu/imu_preintegrator.hpp"

namespace {

namespace fs = fieldslam;
using fs::core::SE3;
using Clock = std::chrono::steady_clock;

constexpr int kLap = 400;              // keyframes per lap (1 m apart)
constexpr int kLoopEvery = 100;        // a closure every this many keyframes from lap 2 on
constexpr double kSpeed = 2.5;         // m/s (IMU variant): a keyframe every 0.4 s
constexpr double kImuRate = 200.0;     // Hz
constexpr double kSigmaT = 0.01;       // m, relative poses and closures
constexpr double kSigmaRDeg = 0.1;     // deg
constexpr int kOnlineIterations = 20;  // GlobalGraphOptions::max_iterations
constexpr int kBatchIterations = 50;   // WindowOptions::batch_max_iterations

double Ms(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

using fs::bench::ThreadCpuMs;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The true pose at path parameter u (keyframes; one keyframe per metre).
SE3 Truth(double u) { return fs::bench::LapTruth(u, kLap); }

fs::core::Matrix6d RegistrationInformation() {
  const double sr = fs::core::DegToRad(kSigmaRDeg);
  fs::core::Matrix6d info = fs::core::Matrix6d::Zero();
  info.diagonal() << Eigen::Vector3d::Constant(1.0 / (kSigmaT * kSigmaT)),
      Eigen::Vector3d::Constant(1.0 / (sr * sr));
  return info;
}

// A measured relative pose: the truth with noise in the factor's own error model.
fs::core::RelativePoseConstraint Measure(int from, int to, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double sr = fs::core::DegToRad(kSigmaRDeg);
  const SE3 truth = Truth(from).Inverse() * Truth(to);
  fs::core::RelativePoseConstraint c;
  c.T_from_to.translation = truth.translation + kSigmaT * Eigen::Vector3d(n(rng), n(rng), n(rng));
  c.T_from_to.rotation =
      truth.rotation * fs::core::ExpSO3(sr * Eigen::Vector3d(n(rng), n(rng), n(rng)));
  c.information = RegistrationInformation();
  return c;
}

struct Graph {
  fs::backends::GraphState state;  // the estimator's graph: keyframes and the archive
  std::vector<std::int64_t> keyframes;
  std::size_t loops = 0;
  double build_s = 0.0;
};

fs::core::Timestamp StampAt(double t) { return 1'000'000'000 + fs::core::FromSeconds(t); }

// IMU samples along the path at constant speed (u = speed * t); body = IMU.
struct ImuPath {
  Eigen::Vector3d bias_gyro{0.002, -0.0015, 0.001};
  Eigen::Vector3d bias_accel{0.03, -0.02, 0.05};
  fs::frontends::imu::ImuOptions options;
  std::mt19937 rng{7};

  static SE3 At(double t) { return Truth(kSpeed * t); }
  static Eigen::Vector3d Velocity(double t) {
    const double h = 1e-4;
    return (At(t + h).translation - At(t - h).translation) / (2.0 * h);
  }
  fs::core::ImuSample Sample(double t) {
    // Central differences of the analytic path: exact to ~1e-7 at these rates.
    const double h = 1e-4;
    const SE3 a = At(t - h), b = At(t), c = At(t + h);
    const Eigen::Vector3d omega = fs::core::LogSO3(a.rotation.conjugate() * c.rotation) / (2 * h);
    const Eigen::Vector3d acc = (c.translation - 2.0 * b.translation + a.translation) / (h * h);
    const Eigen::Vector3d g(0.0, 0.0, -options.gravity_magnitude);
    std::normal_distribution<double> n(0.0, 1.0);
    const double sg = options.gyro_noise_density * std::sqrt(kImuRate);
    const double sa = options.accel_noise_density * std::sqrt(kImuRate);
    fs::core::ImuSample s;
    s.stamp_ns = StampAt(t);
    s.gyro = omega + bias_gyro + sg * Eigen::Vector3d(n(rng), n(rng), n(rng));
    s.accel = b.rotation.conjugate() * (acc - g) + bias_accel +
              sa * Eigen::Vector3d(n(rng), n(rng), n(rng));
    return s;
  }
};

Graph Build(int n, bool imu) {
  const auto t0 = Clock::now();
  Graph g;
  std::mt19937 rng(1);
  const fs::backends::WindowOptions wo;
  std::vector<SE3> start(static_cast<std::size_t>(n));
  std::vector<fs::backends::WindowFactor> factors;
  start[0] = Truth(0);
  for (int k = 1; k < n; ++k) {
    fs::core::RelativePoseConstraint c = Measure(k - 1, k, rng);
    c.source = "lidar";
    start[static_cast<std::size_t>(k)] = start[static_cast<std::size_t>(k - 1)] * c.T_from_to;
    factors.push_back(fs::backends::MakeRelativePoseFactor(c, k - 1, k));
    const int lap = k / kLap;
    if (lap >= 1 && k % kLoopEvery == 0) {
      // A closure to the same place on an earlier lap (which one varies, as place recognition
      // would find); the window would then hold the anchored value.
      const int earlier = static_cast<int>((g.loops * 7) % static_cast<std::size_t>(lap));
      const int from = k - (lap - earlier) * kLap;
      fs::core::RelativePoseConstraint loop = Measure(from, k, rng);
      loop.source = "loop";
      loop.loop_closure = true;
      fs::backends::WindowFactor f = fs::backends::MakeRelativePoseFactor(loop, from, k);
      f.loss = fs::backends::LoopLossOf(wo);
      factors.push_back(std::move(f));
      start[static_cast<std::size_t>(k)] = start[static_cast<std::size_t>(from)] * loop.T_from_to;
      g.loops += 1;
    }
  }
  ImuPath path;
  for (int k = 0; k < n; ++k) {
    fs::core::NavState s;
    s.stamp_ns = StampAt(k / kSpeed);
    s.T_world_body = start[static_cast<std::size_t>(k)];
    if (imu) {
      // Velocity as the start pose's heading error turns it; biases not yet known.
      const double t = k / kSpeed;
      const SE3 truth = Truth(k);
      s.v_world = s.T_world_body.rotation * truth.rotation.conjugate() * ImuPath::Velocity(t);
    }
    g.state.InsertKeyframe(k, s);
    g.keyframes.push_back(k);
  }
  // The gauge as Estimator::AddGauge sets it.
  const fs::backends::EstimatorOptions eo;
  const double sp = eo.initial_position_sigma_m;
  const double sy = fs::core::DegToRad(eo.initial_yaw_sigma_deg);
  fs::core::Matrix6d info = fs::core::Matrix6d::Zero();
  info.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() / (sp * sp);
  if (imu) {
    const double st = fs::core::DegToRad(eo.initial_tilt_sigma_deg);
    const Eigen::Vector3d z = start[0].rotation.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Matrix3d P = z * z.transpose();
    info.bottomRightCorner<3, 3>() = P / (sy * sy) + (Eigen::Matrix3d::Identity() - P) / (st * st);
  } else {
    info.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() / (sy * sy);
  }
  g.state.Archive(fs::backends::MakePosePrior(0, start[0], info));
  if (imu) {
    Eigen::Matrix<double, 9, 1> sigmas;
    sigmas << Eigen::Vector3d::Constant(eo.initial_velocity_sigma_mps),
        Eigen::Vector3d::Constant(eo.initial_gyro_bias_sigma),
        Eigen::Vector3d::Constant(eo.initial_accel_bias_sigma);
    g.state.Archive(fs::backends::MakeSpeedBiasPrior(0, g.state.Keyframe(0).state, sigmas));
  }
  // The archive in the order a run fills it: per keyframe its relative pose, closure and IMU.
  std::size_t next = 0;
  for (int k = 1; k < n; ++k) {
    while (next < factors.size() && factors[next].blocks.back().id == k)
      g.state.Archive(factors[next++]);
    if (!imu) continue;
    std::vector<fs::core::ImuSample> samples;
    const double ta = (k - 1) / kSpeed, tb = k / kSpeed;
    const int steps = static_cast<int>(std::lround((tb - ta) * kImuRate));
    for (int i = 0; i <= steps; ++i) samples.push_back(path.Sample(ta + i / kImuRate));
    fs::core::ImuConstraint c;
    // Integrated at zero bias, as before the estimator knows it.
    c.preintegrated =
        fs::frontends::imu::Preintegrate(samples, samples.front().stamp_ns, samples.back().stamp_ns,
                                         fs::core::ImuBias{}, path.options);
    g.state.Archive(fs::backends::MakeImuFactor(c, k - 1, k));
  }
  g.build_s = Ms(t0) * 1e-3;
  return g;
}

// What Estimator::PrepareGlobalSolve does for a graph without GNSS or landmarks.
fs::backends::GlobalSolveJob Prepare(const Graph& g, int max_iterations) {
  fs::backends::GlobalSolveJob job;
  job.state = g.state.CopyForSolve();
  job.max_iterations = max_iterations;
  job.trigger_keyframe = g.state.Newest().id;
  for (const auto& [stamp, id] : g.state.IdsByStamp()) job.keyframes.push_back(id);
  job.factors.insert(job.factors.end(), g.state.archive().begin(), g.state.archive().end());
  return job;
}

double WorstError(const fs::backends::GraphState& s, int n) {
  double worst = 0.0;
  for (int k = 0; k < n; ++k)
    worst = std::max(worst,
                     (s.Keyframe(k).state.T_world_body.translation - Truth(k).translation).norm());
  return worst;
}

void Run(int n, bool imu, int reps) {
  const Graph g = Build(n, imu);
  // Preparation on the estimator's thread: the copy of the state, then of the factor list.
  std::vector<double> copy_state, copy_factors;
  for (int r = 0; r < 20; ++r) {
    const auto t0 = Clock::now();
    fs::backends::GraphState state = g.state.CopyForSolve();
    copy_state.push_back(Ms(t0));
    const auto t1 = Clock::now();
    std::vector<fs::backends::WindowFactor> factors(g.state.archive());
    copy_factors.push_back(Ms(t1));
  }
  std::vector<double> prepare;
  for (int r = 0; r < 20; ++r) {
    const auto t0 = Clock::now();
    fs::backends::GlobalSolveJob job = Prepare(g, kOnlineIterations);
    prepare.push_back(Ms(t0));
  }
  std::printf(
      "%d keyframes%s: %zu factors (%zu loop closures), built in %.1f s; start worst "
      "error %.2f m\n",
      n, imu ? " + IMU" : "", g.state.archive().size(), g.loops, g.build_s, WorstError(g.state, n));
  std::printf(
      "  prepare: CopyForSolve %.2f ms + factor copy %.2f ms; the whole job %.2f ms "
      "(medians of 20)\n",
      Median(copy_state), Median(copy_factors), Median(prepare));
  for (int iterations : {kOnlineIterations, kBatchIterations}) {
    std::vector<double> wall, cpu, ceres;
    fs::backends::GlobalSolveResult last;
    for (int r = 0; r < reps; ++r) {
      fs::backends::GlobalSolveJob job = Prepare(g, iterations);
      const double c0 = ThreadCpuMs();
      last = fs::backends::GlobalGraph::Solve(std::move(job), fs::backends::WindowOptions{});
      cpu.push_back(ThreadCpuMs() - c0);
      wall.push_back(last.wall_ms);
      ceres.push_back(last.report.solve_ms);
    }
    // Ceres counts its iteration 0 (the initial evaluation) in Summary::iterations.
    std::printf(
        "  max_iterations %d: solve %.0f ms wall, %.0f ms CPU (Ceres %.0f ms wall; medians "
        "of %d), %d LM iterations, cost %.3g -> %.3g, worst error %.3f m, %s: %s\n",
        iterations, Median(wall), Median(cpu), Median(ceres), reps, last.report.iterations - 1,
        last.report.initial_cost, last.report.final_cost, WorstError(last.state, n),
        last.report.usable ? "usable" : "NOT usable", last.report.message.c_str());
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  bool imu = false;
  int reps = 3;
  std::vector<int> sizes;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--imu") {
      imu = true;
    } else if (a == "--reps" && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else {
      sizes.push_back(std::atoi(a.c_str()));
    }
  }
  if (sizes.empty()) sizes = {1000, 10000};
  for (int n : sizes) Run(n, imu, reps);
  return 0;
}
