// Place recognition speed: the Scan Context of a real KITTI scan (HDL-64, ../shared/data/
// kitti_scans/000000.bin, about 124k points), a query against databases of 1,000 and 10,000
// keyframes (the KITTI descriptor turned by a random shift with per-bin noise and dropouts, so
// ring keys differ), the amortized Add (tree rebuilds included), and PCM on 30 candidates
// (8 true loops, 22 wrong, on a drifting two-lap trajectory of 200 keyframes).
//
//   bench_loop_scan_context_bench [Google Benchmark flags]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "frontends/loop/pcm.hpp"
#include "frontends/loop/scan_context.hpp"
#include "io/kitti_bin_io.hpp"

namespace {

using fieldslam::core::Matrix6d;
using fieldslam::core::SE3;
using fieldslam::core::Vector6d;
namespace loop = fieldslam::frontends::loop;

const std::vector<Eigen::Vector3f>& KittiScan() {
  static const std::vector<Eigen::Vector3f> points = [] {
    std::vector<Eigen::Vector3f> out;
    const std::string path = std::string(FIELDSLAM_SHARED_DATA_DIR) + "/kitti_scans/000000.bin";
    if (!std::filesystem::exists(path)) return out;
    for (const auto& p : fieldslam::io::ReadKittiBin(path).scan.points) out.push_back(p.position);
    return out;
  }();
  return points;
}

void BM_ScanContextDescriptorKitti(benchmark::State& state) {
  const auto& points = KittiScan();
  if (points.empty()) {
    state.SkipWithError("../shared/data/kitti_scans is absent");
    return;
  }
  const loop::ScanContextOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(loop::MakeScanContext(points, o));
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_ScanContextDescriptorKitti)->Unit(benchmark::kMillisecond);

// A variant of the KITTI descriptor: turned by a random whole-sector shift, each bin scaled by
// 1 + N(0, 0.15^2), one bin in ten emptied.
loop::ScanContext Variant(const loop::ScanContext& base, std::mt19937_64& rng) {
  std::normal_distribution<float> noise(0.0f, 0.15f);
  std::uniform_int_distribution<int> shift(0, base.num_sectors - 1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const int k = shift(rng);
  const std::size_t rings = static_cast<std::size_t>(base.num_rings);
  std::vector<float> bins(base.bins.size());
  for (int s = 0; s < base.num_sectors; ++s) {
    const std::size_t from = static_cast<std::size_t>((s + k) % base.num_sectors) * rings;
    for (std::size_t r = 0; r < rings; ++r) {
      const float b = base.bins[from + r] * (1.0f + noise(rng));
      bins[static_cast<std::size_t>(s) * rings + r] = u(rng) < 0.1f ? 0.0f : std::max(0.0f, b);
    }
  }
  return loop::ScanContextFromBins(base.num_rings, base.num_sectors, std::move(bins));
}

struct Database {
  loop::ScanContextDatabase db;
  std::vector<loop::ScanContext> queries;
};

// `n` keyframes 1 s apart with the default options, and 64 query descriptors.
const Database& DatabaseOf(std::size_t n, int shift_search_sectors) {
  static std::vector<std::pair<std::pair<std::size_t, int>, std::unique_ptr<Database>>> cache;
  for (const auto& c : cache) {
    if (c.first == std::make_pair(n, shift_search_sectors)) return *c.second;
  }
  loop::ScanContextOptions o;
  o.shift_search_sectors = shift_search_sectors;
  auto d = std::make_unique<Database>(Database{loop::ScanContextDatabase(o), {}});
  const loop::ScanContext base = loop::MakeScanContext(KittiScan(), o);
  std::mt19937_64 rng(7);
  for (std::size_t i = 0; i < n; ++i) {
    d->db.Add(static_cast<std::int64_t>(i), static_cast<std::int64_t>(i) * 1'000'000'000,
              Variant(base, rng));
  }
  for (int q = 0; q < 64; ++q) d->queries.push_back(Variant(base, rng));
  cache.emplace_back(std::make_pair(n, shift_search_sectors), std::move(d));
  return *cache.back().second;
}

// Args: database size, shift_search_sectors (3: the default window, -1: every shift).
void BM_ScanContextQuery(benchmark::State& state) {
  if (KittiScan().empty()) {
    state.SkipWithError("../shared/data/kitti_scans is absent");
    return;
  }
  const auto n = static_cast<std::size_t>(state.range(0));
  const Database& d = DatabaseOf(n, static_cast<int>(state.range(1)));
  const std::int64_t now = static_cast<std::int64_t>(n) * 1'000'000'000;
  std::size_t q = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(d.db.Query(d.queries[q], now));
    q = (q + 1) % d.queries.size();
  }
}
BENCHMARK(BM_ScanContextQuery)
    ->Args({1000, 3})
    ->Args({10000, 3})
    ->Args({10000, -1})
    ->Unit(benchmark::kMicrosecond);

// Adds 10,000 keyframes (kd-tree rebuilt every tree_rebuild_every = 50): time per Add.
void BM_ScanContextAdd10000(benchmark::State& state) {
  if (KittiScan().empty()) {
    state.SkipWithError("../shared/data/kitti_scans is absent");
    return;
  }
  const loop::ScanContextOptions o;
  const loop::ScanContext base = loop::MakeScanContext(KittiScan(), o);
  std::mt19937_64 rng(9);
  std::vector<loop::ScanContext> descriptors;
  for (int i = 0; i < 10000; ++i) descriptors.push_back(Variant(base, rng));
  for (auto _ : state) {
    loop::ScanContextDatabase db(o);
    for (std::size_t i = 0; i < descriptors.size(); ++i) {
      db.Add(static_cast<std::int64_t>(i), static_cast<std::int64_t>(i), descriptors[i]);
    }
    benchmark::DoNotOptimize(db.size());
  }
  state.SetItemsProcessed(state.iterations() * 10000);
}
BENCHMARK(BM_ScanContextAdd10000)->Unit(benchmark::kMillisecond);

// The PCM fixture: two laps of a 20 m circle (100 keyframes a lap) with a drifting odometry
// chain, 8 true loops between the laps and 22 wrong ones.
struct PcmProblem {
  std::vector<SE3> step;  // measured T_k_k+1
  Matrix6d step_covariance = Matrix6d::Zero();
  std::vector<loop::LoopCandidate> candidates;

  static Matrix6d J(const SE3& T) {
    Matrix6d j = Matrix6d::Identity();
    j.topLeftCorner<3, 3>() = T.rotation.toRotationMatrix().transpose();
    return j;
  }
  loop::RelativePoseEstimate Between(std::int64_t a, std::int64_t b) const {
    const auto lo = static_cast<std::size_t>(std::min(a, b));
    const auto hi = static_cast<std::size_t>(std::max(a, b));
    SE3 T;
    Matrix6d right = Matrix6d::Zero();
    for (std::size_t k = lo; k < hi; ++k) {
      const Matrix6d Ad = step[k].Inverse().Adjoint();
      right = Ad * right * Ad.transpose() + J(step[k]) * step_covariance * J(step[k]).transpose();
      T = T * step[k];
    }
    loop::RelativePoseEstimate r;
    if (a > b) {
      const Matrix6d Ad = T.Adjoint();
      right = Ad * right * Ad.transpose();
      T = T.Inverse();
    }
    const Matrix6d ji = J(T).inverse();
    r.T_a_b = T;
    r.covariance = ji * right * ji.transpose();
    return r;
  }
};

const PcmProblem& Problem() {
  static const PcmProblem p = [] {
    PcmProblem p;
    std::mt19937_64 rng(11);
    std::normal_distribution<double> n01(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    auto perturbed = [&](const SE3& T, const Vector6d& sigma) {
      Vector6d d;
      for (int k = 0; k < 6; ++k) d[k] = sigma[k] * n01(rng);
      return SE3(T.rotation * fieldslam::core::ExpSO3(d.tail<3>()), T.translation + d.head<3>());
    };
    std::vector<SE3> truth;
    for (int k = 0; k < 200; ++k) {
      const double a = 2.0 * M_PI * k / 100.0;
      truth.emplace_back(
          Eigen::Quaterniond(Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ())),
          Eigen::Vector3d(20.0 * std::cos(a), 20.0 * std::sin(a), 0.0));
    }
    Vector6d so, sl;
    so << 0.05, 0.05, 0.02, 0.002, 0.002, 0.01;
    sl << 0.05, 0.05, 0.05, 0.005, 0.005, 0.005;
    p.step_covariance = (2.0 * so).cwiseAbs2().asDiagonal();
    for (std::size_t k = 0; k + 1 < truth.size(); ++k) {
      p.step.push_back(perturbed(truth[k].Inverse() * truth[k + 1], so));
    }
    const Matrix6d cov = (2.0 * sl).cwiseAbs2().asDiagonal();
    for (int j = 0; j < 30; ++j) {
      loop::LoopCandidate c;
      c.covariance = cov;
      if (j < 8) {
        c.to_id = 103 + 12 * j;
        c.from_id = c.to_id - 100;
        c.T_from_to = perturbed(truth[static_cast<std::size_t>(c.from_id)].Inverse() *
                                    truth[static_cast<std::size_t>(c.to_id)],
                                sl);
      } else {
        c.to_id = 100 + static_cast<std::int64_t>(99.0 * u(rng));
        c.from_id = (c.to_id - 100 + 25 + static_cast<std::int64_t>(50.0 * u(rng))) % 100;
        c.T_from_to = SE3(
            Eigen::Quaterniond(Eigen::AngleAxisd(2.0 * M_PI * u(rng), Eigen::Vector3d::UnitZ())),
            Eigen::Vector3d(6.0 * u(rng) - 3.0, 6.0 * u(rng) - 3.0, 0.1));
      }
      p.candidates.push_back(c);
    }
    return p;
  }();
  return p;
}

// All 30 at once (AddAll): 435 pair cycles (each with two odometry look-ups) and one clique.
void BM_PcmBatch30(benchmark::State& state) {
  const PcmProblem& p = Problem();
  const loop::RelativePoseOf relative = [&p](std::int64_t a, std::int64_t b) {
    return std::optional<loop::RelativePoseEstimate>(p.Between(a, b));
  };
  std::size_t accepted = 0;
  for (auto _ : state) {
    accepted = loop::SelectConsistentLoops(p.candidates, relative, {}).accepted.size();
  }
  state.counters["accepted"] = static_cast<double>(accepted);
}
BENCHMARK(BM_PcmBatch30)->Unit(benchmark::kMillisecond);

// The odometry look-ups of the problem, computed once and then served from a map.
loop::RelativePoseOf CachedRelative() {
  const PcmProblem& p = Problem();
  auto cache = std::make_shared<
      std::map<std::pair<std::int64_t, std::int64_t>, loop::RelativePoseEstimate>>();
  return [&p, cache](std::int64_t a, std::int64_t b) {
    auto it = cache->find({a, b});
    if (it == cache->end()) it = cache->emplace(std::make_pair(a, b), p.Between(a, b)).first;
    return std::optional<loop::RelativePoseEstimate>(it->second);
  };
}

// The same with the odometry look-ups cached: the PCM's own cost.
void BM_PcmBatch30CachedOdometry(benchmark::State& state) {
  const PcmProblem& p = Problem();
  const loop::RelativePoseOf relative = CachedRelative();
  loop::SelectConsistentLoops(p.candidates, relative, {});  // fills the cache
  std::size_t accepted = 0;
  for (auto _ : state) {
    accepted = loop::SelectConsistentLoops(p.candidates, relative, {}).accepted.size();
  }
  state.counters["accepted"] = static_cast<double>(accepted);
}
BENCHMARK(BM_PcmBatch30CachedOdometry)->Unit(benchmark::kMicrosecond);

// One by one (Add, a clique per candidate), odometry cached: the whole sequence of 30.
void BM_PcmIncremental30CachedOdometry(benchmark::State& state) {
  const PcmProblem& p = Problem();
  const loop::RelativePoseOf relative = CachedRelative();
  loop::SelectConsistentLoops(p.candidates, relative, {});  // fills the cache
  std::size_t accepted = 0;
  for (auto _ : state) {
    loop::PairwiseConsistency pcm({}, relative);
    for (const auto& c : p.candidates) accepted = pcm.Add(c).accepted.size();
  }
  state.counters["accepted"] = static_cast<double>(accepted);
}
BENCHMARK(BM_PcmIncremental30CachedOdometry)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
