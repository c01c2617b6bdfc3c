// Latency of Estimator::Feed, every call timed, on a long synthetic run with and without the
// online global graph (backend.global_graph.online), both in one invocation on the same stream.
// The question: does the sensor-rate path wait for the global graph?
//
// The stream: external odometry at 10 Hz (the odometry frontend), 0.25 m apart on laps of 400 m
// (a wavy circle), drifting like a random walk (2 mm and 0.01 deg per pose); a keyframe every
// metre. A scripted loop frontend closes a loop every few keyframes from the second lap on, to
// the same place on an earlier lap (1 cm / 0.1 deg, the default robust loop loss), as in
// test/backends/global_graph_test.cpp. Window and solver settings are the defaults (N = 10,
// DENSE_SCHUR, covariances on); the final batch is off (Finish is not the sensor-rate path).
// Each Feed is classified by what it did: no keyframe, a keyframe, or a keyframe that also took
// a global result and/or prepared a job (estimator.timing()'s backend.global_* counts moved).
//
// Usage: bench_latency [--keyframes N] [--loop-every K] [--speedup X] [--rounds R]
//   --speedup X: feed at X times the sensor rate (sleeping between measurements; the sleep is
//   not timed); 0 (the default): as fast as the estimator takes them.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "backends/estimator.hpp"
#include "bench/backends/lap_path.hpp"
#include "core/se3.hpp"
#include "core/units.hpp"
#include "frontends/odometry/odometry_frontend.hpp"

namespace {

namespace fs = fieldslam;
using fs::core::SE3;
using Clock = std::chrono::steady_clock;

constexpr double kLapM = 400.0;
constexpr double kStepM = 0.25;                  // odometry pose spacing
constexpr std::int64_t kPeriodNs = 100'000'000;  // 10 Hz
constexpr std::int64_t kStartNs = 1'000'000'000;

SE3 Truth(double u) { return fs::bench::LapTruth(u, kLapM); }  // u: path length, m

using fs::bench::ThreadCpuMs;

double PathAt(fs::core::Timestamp stamp) {
  return kStepM * static_cast<double>((stamp - kStartNs) / kPeriodNs);
}

// Closes a loop at every loop_every-th keyframe of the later laps, to the keyframe nearest the
// same place on an earlier lap (which lap varies, as place recognition would find).
class Revisits final : public fs::frontends::Frontend {
 public:
  explicit Revisits(int loop_every) : loop_every_(loop_every) {}
  std::string name() const override { return "loops"; }
  void Consume(const fs::core::Measurement&, fs::frontends::EstimatorContext&) override {}
  void OnKeyframe(std::optional<fs::core::Timestamp>, fs::core::Timestamp stamp,
                  fs::frontends::EstimatorContext& ctx) override {
    stamps_.push_back(stamp);
    const double u = PathAt(stamp);
    const int lap = static_cast<int>(u / kLapM);
    if (lap < 1 || stamps_.size() % static_cast<std::size_t>(loop_every_) != 0) return;
    const int earlier = static_cast<int>((loops_ * 7) % static_cast<std::size_t>(lap));
    const double target = u - (lap - earlier) * kLapM;
    auto it = std::lower_bound(stamps_.begin(), stamps_.end(), target,
                               [](fs::core::Timestamp s, double v) { return PathAt(s) < v; });
    if (it == stamps_.end()) return;
    if (it != stamps_.begin() && target - PathAt(*std::prev(it)) < PathAt(*it) - target) --it;
    std::normal_distribution<double> n(0.0, 1.0);
    const double sr = fs::core::DegToRad(0.1);
    fs::core::RelativePoseConstraint r;
    r.from_ns = *it;
    r.to_ns = stamp;
    const SE3 truth = Truth(PathAt(*it)).Inverse() * Truth(u);
    r.T_from_to.translation = truth.translation + 0.01 * Eigen::Vector3d(n(rng_), n(rng_), n(rng_));
    r.T_from_to.rotation =
        truth.rotation * fs::core::ExpSO3(sr * Eigen::Vector3d(n(rng_), n(rng_), n(rng_)));
    r.information.setZero();
    r.information.diagonal() << 1e4, 1e4, 1e4, Eigen::Vector3d::Constant(1.0 / (sr * sr));
    r.source = "loops";
    r.loop_closure = true;
    ctx.Add(r);
    loops_ += 1;
  }

 private:
  int loop_every_;
  std::vector<fs::core::Timestamp> stamps_;
  std::size_t loops_ = 0;
  std::mt19937 rng_{3};
};

std::vector<fs::core::OdometryPose> Stream(int keyframes) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  const double sr = fs::core::DegToRad(0.01);
  const int poses = keyframes * static_cast<int>(std::lround(1.0 / kStepM));
  std::vector<fs::core::OdometryPose> out;
  SE3 odom = Truth(0.0);
  for (int i = 0; i < poses; ++i) {
    if (i > 0) {
      SE3 step = Truth((i - 1) * kStepM).Inverse() * Truth(i * kStepM);
      step.translation += 0.002 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      step.rotation =
          step.rotation * fs::core::ExpSO3(sr * Eigen::Vector3d(n(rng), n(rng), n(rng)));
      odom = odom * step;
    }
    fs::core::OdometryPose p;
    p.stamp_ns = kStartNs + i * kPeriodNs;
    p.index = i;
    p.t_odom_body = odom.translation;
    const Eigen::Quaterniond q = odom.rotation.normalized();
    p.q_odom_body = Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
    out.push_back(p);
  }
  return out;
}

struct Stats {
  std::size_t n = 0;
  double mean = 0, p50 = 0, p99 = 0, p999 = 0, max = 0;
};

Stats StatsOf(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (double x : v) sum += x;
  const auto at = [&v](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
  };
  s.mean = sum / static_cast<double>(v.size());
  s.p50 = at(0.5);
  s.p99 = at(0.99);
  s.p999 = at(0.999);
  s.max = v.back();
  return s;
}

struct Times {
  std::vector<double> wall, cpu;  // ms
  void Add(double w, double c) {
    wall.push_back(w);
    cpu.push_back(c);
  }
};

struct RunResult {
  Times all, plain, keyframe, global;  // Feed times by class
  // Per Feed with global work: keyframes then, wall and CPU of the Feed, the prepare's wall.
  struct GlobalFeed {
    std::size_t keyframes;
    double wall, cpu, prepare;
  };
  std::vector<GlobalFeed> global_feeds;
  double wall_s = 0.0;
  double started = 0, applied = 0, unusable = 0, revisions = 0;
  fs::backends::ModuleTiming solve, prepare, window;
  double final_worst_m = 0.0;
};

std::size_t CountOf(const fs::backends::Estimator& e, const char* kind) {
  const auto& t = e.timing();
  const auto b = t.find("backend");
  if (b == t.end()) return 0;
  const auto k = b->second.find(kind);
  return k == b->second.end() ? 0 : k->second.count;
}

double TotalOf(const fs::backends::Estimator& e, const char* kind) {
  const auto& t = e.timing();
  const auto b = t.find("backend");
  if (b == t.end()) return 0.0;
  const auto k = b->second.find(kind);
  return k == b->second.end() ? 0.0 : k->second.total_ms;
}

RunResult Run(const std::vector<fs::core::OdometryPose>& stream, bool online, int loop_every,
              double speedup) {
  fs::backends::EstimatorOptions eo;
  eo.frontends = {"odometry", "loops"};
  eo.keyframe_min_translation_m = 0.9;  // every fourth pose
  fs::backends::WindowOptions wo;
  wo.final_batch = false;
  wo.global_graph.online = online;
  std::vector<std::unique_ptr<fs::frontends::Frontend>> fronts;
  fronts.push_back(std::make_unique<fs::frontends::odometry::OdometryFrontend>(
      fs::frontends::odometry::OdometryOptions{}));
  fronts.push_back(std::make_unique<Revisits>(loop_every));
  fs::backends::Estimator estimator(eo, wo, std::move(fronts));
  RunResult r;
  r.all.wall.reserve(stream.size());
  r.all.cpu.reserve(stream.size());
  const auto start = Clock::now();
  for (const fs::core::OdometryPose& p : stream) {
    if (speedup > 0.0)
      std::this_thread::sleep_until(start +
                                    std::chrono::nanoseconds(static_cast<std::int64_t>(
                                        static_cast<double>(p.stamp_ns - kStartNs) / speedup)));
    const std::size_t solves = CountOf(estimator, "solve");
    const std::size_t global =
        CountOf(estimator, "global_solve") + CountOf(estimator, "global_prepare");
    const double prepared = TotalOf(estimator, "global_prepare");
    const fs::core::Measurement m(p);
    const double c0 = ThreadCpuMs();
    const auto t0 = Clock::now();
    estimator.Feed(m);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const double cpu = ThreadCpuMs() - c0;
    r.all.Add(ms, cpu);
    if (CountOf(estimator, "global_solve") + CountOf(estimator, "global_prepare") != global) {
      r.global.Add(ms, cpu);
      r.global_feeds.push_back(
          {CountOf(estimator, "solve"), ms, cpu, TotalOf(estimator, "global_prepare") - prepared});
    } else if (CountOf(estimator, "solve") != solves) {
      r.keyframe.Add(ms, cpu);
    } else {
      r.plain.Add(ms, cpu);
    }
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  const auto& t = estimator.timing().at("backend");
  r.window = t.at("solve");
  if (t.count("global_solve")) r.solve = t.at("global_solve");
  if (t.count("global_prepare")) r.prepare = t.at("global_prepare");
  const fs::core::Counters backend = estimator.Diagnostics().at("backend");
  r.started = backend.ValueOr("global_solves_started", 0.0);
  r.applied = backend.ValueOr("global_solves_applied", 0.0);
  r.unusable = backend.ValueOr("global_solves_unusable", 0.0);
  r.revisions = backend.ValueOr("global_revisions", 0.0);
  estimator.Finish();  // no final batch: the window's estimates, the same in both runs
  // The estimator's world is the first keyframe's body frame.
  const SE3 T_world_truth = Truth(0.0).Inverse();
  for (const auto& kf : estimator.Keyframes())
    r.final_worst_m =
        std::max(r.final_worst_m, (kf.state.T_world_body.translation -
                                   (T_world_truth * Truth(PathAt(kf.state.stamp_ns))).translation)
                                      .norm());
  return r;
}

void Print(const char* what, const Times& t) {
  const Stats w = StatsOf(t.wall);
  const Stats c = StatsOf(t.cpu);
  std::printf("  %-34s %6zu  wall: mean %7.3f p50 %7.3f p99 %7.3f p99.9 %7.3f max %8.3f ms\n", what,
              w.n, w.mean, w.p50, w.p99, w.p999, w.max);
  std::printf("  %-34s %6s  CPU:  mean %7.3f p50 %7.3f p99 %7.3f p99.9 %7.3f max %8.3f ms\n", "",
              "", c.mean, c.p50, c.p99, c.p999, c.max);
}

void Report(const char* name, const RunResult& r) {
  std::printf("%s: %.1f s wall; window solve %.3f ms per keyframe (max %.2f ms, %zu keyframes)\n",
              name, r.wall_s, r.window.total_ms / static_cast<double>(r.window.count),
              r.window.max_ms, r.window.count);
  Print("every Feed", r.all);
  Print("Feed without a keyframe", r.plain);
  Print("Feed with a keyframe", r.keyframe);
  Print("Feed with a keyframe + global work", r.global);
  // Global work by graph size: what it costs grows with the keyframes.
  const std::size_t quarter = (r.window.count + 3) / 4;
  for (std::size_t q = 0; q < 4 && !r.global_feeds.empty(); ++q) {
    std::size_t n = 0;
    double wall = 0, cpu = 0, prepare = 0, wall_max = 0, cpu_max = 0;
    for (const auto& g : r.global_feeds) {
      if (g.keyframes <= q * quarter || g.keyframes > (q + 1) * quarter) continue;
      n += 1;
      wall += g.wall;
      cpu += g.cpu;
      prepare += g.prepare;
      wall_max = std::max(wall_max, g.wall);
      cpu_max = std::max(cpu_max, g.cpu);
    }
    if (n == 0) continue;
    const double k = static_cast<double>(n);
    std::printf(
        "    at %5zu-%5zu keyframes: %3zu Feeds, wall mean %6.2f max %6.2f ms, CPU mean "
        "%6.2f max %6.2f ms, of which prepare %5.2f ms (wall, mean)\n",
        q * quarter + 1, (q + 1) * quarter, n, wall / k, wall_max, cpu / k, cpu_max, prepare / k);
  }
  if (r.started > 0)
    std::printf(
        "  online solves: %.0f started, %.0f applied, %.0f unusable, %.0f revisions; "
        "solve %.0f ms mean, %.0f ms max (%zu taken); prepare %.2f ms mean, %.2f ms max\n",
        r.started, r.applied, r.unusable, r.revisions,
        r.solve.count ? r.solve.total_ms / static_cast<double>(r.solve.count) : 0.0, r.solve.max_ms,
        r.solve.count,
        r.prepare.count ? r.prepare.total_ms / static_cast<double>(r.prepare.count) : 0.0,
        r.prepare.max_ms);
  std::printf("  final window estimates: worst error %.3f m\n", r.final_worst_m);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int keyframes = 10000;
  int loop_every = 5;
  int rounds = 1;
  double speedup = 0.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--keyframes")
      keyframes = std::atoi(argv[i + 1]);
    else if (a == "--loop-every")
      loop_every = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--speedup")
      speedup = std::atof(argv[i + 1]);
    else if (a == "--rounds")
      rounds = std::max(1, std::atoi(argv[i + 1]));
  }
  const std::vector<fs::core::OdometryPose> stream = Stream(keyframes);
  std::printf(
      "%zu odometry poses at 10 Hz (%d keyframes, %.0f laps), a loop closure every %d "
      "keyframes from lap 2, %s\n",
      stream.size(), keyframes, keyframes / kLapM, loop_every,
      speedup > 0.0 ? ("fed at " + std::to_string(speedup) + "x the sensor rate").c_str()
                    : "fed as fast as the estimator takes it");
  for (int round = 0; round < rounds; ++round) {
    Report("online global graph off", Run(stream, false, loop_every, speedup));
    Report("online global graph on ", Run(stream, true, loop_every, speedup));
  }
  return 0;
}
