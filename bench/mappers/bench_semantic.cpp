// The semantic mapper's cost per (VLP-16 scan, 752 x 480 image) pair, on one core: (a)
// KeyframeLabeler::Label (points into the camera with extrinsics, intrinsics and distortion,
// the depth test, the labels of the label image), (b) inserting its labeled points into the
// SemanticVoxelMap in the world frame (0.05 m voxels, Bayesian fusion, the default confusion
// model), and (a) + (b) together; then the classical labeler on the colour images instead of
// the label images. The flight: a 10 s simulated forest (bench/mappers/semantic_flight.hpp;
// FIELDSLAM_SEMANTIC_BENCH_DATASET=DIR reuses one), placed with the ground-truth poses.
// Every benchmark iteration runs the whole flight; `per_pair` is the time per pair (CPU time:
// run it under `taskset -c 0`), the _ms counters are wall times of single pairs.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "mappers/semantic/semantic_voxel_map.hpp"
#include "semantic_flight.hpp"

namespace fieldslam::bench {
namespace {

namespace ms = mappers::semantic;

ms::SemanticVoxelMap MakeMap(const SemanticFlight& f) {
  const int none = f.table.none().value_or(-1);
  return ms::SemanticVoxelMap(
      f.options.voxel_size_m, ms::Fusion::kBayesian,
      ms::ConfusionModel::Uniform(f.table.size(), f.options.label_accuracy, none),
      f.options.probability_floor, none);
}

const core::Measurement& ImageOf(const SemanticPair& p, bool classical) {
  return classical ? p.color : p.label;
}

// (b): the labeled points into the map in the world frame, as SemanticMapper writes them.
void Fuse(const ms::LabeledPoints& l, const core::SE3& T_world_body, ms::SemanticVoxelMap* map) {
  const Eigen::Matrix3f R = T_world_body.rotation.toRotationMatrix().cast<float>();
  const Eigen::Vector3f t = T_world_body.translation.cast<float>();
  for (std::size_t i = 0; i < l.points.size(); ++i)
    map->Insert(R * l.points[i] + t, l.labels[i], l.confidences[i]);
}

Eigen::Matrix3f Up(const SemanticPair& p) {
  return p.T_world_body.rotation.toRotationMatrix().cast<float>();
}

void SetPerPair(benchmark::State& state, std::size_t pairs) {
  state.counters["pairs"] = static_cast<double>(pairs);
  state.counters["per_pair"] =
      benchmark::Counter(static_cast<double>(pairs), benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

bool Usable(const SemanticFlight& f, bool classical, benchmark::State& state) {
  if (classical && !std::all_of(f.pairs.begin(), f.pairs.end(),
                                [](const SemanticPair& p) { return p.has_color; })) {
    state.SkipWithError(
        "the flight has no colour images (simulate with "
        "--set sim.camera.write_color=true)");
    return false;
  }
  return true;
}

// (a): labeling only.
void BM_LabelPerPair(benchmark::State& state, bool classical) {
  const SemanticFlight& f = Flight();
  if (!Usable(f, classical, state)) return;
  auto labeler = MakeLabeler(f, classical ? "classical" : "labels");
  ms::LabeledPoints out;
  std::size_t points = 0, visible = 0, labeled = 0;
  for (auto _ : state) {
    for (const SemanticPair& p : f.pairs) {
      const ms::LabelOutcome r =
          labeler->Label(p.data, *p.data.points_body, ImageOf(p, classical), Up(p), &out);
      benchmark::DoNotOptimize(out.points.data());
      points += p.data.points_body->size();
      visible += r.visible;
      labeled += r.labeled;
    }
  }
  const double n = static_cast<double>(state.iterations() * f.pairs.size());
  SetPerPair(state, f.pairs.size());
  state.counters["points"] = static_cast<double>(points) / n;
  state.counters["visible"] = static_cast<double>(visible) / n;
  state.counters["labeled"] = static_cast<double>(labeled) / n;
}

// (b): fusion only, the labels computed beforehand; a fresh map per flight (its growth timed).
void BM_FusePerPair(benchmark::State& state, bool classical) {
  const SemanticFlight& f = Flight();
  if (!Usable(f, classical, state)) return;
  auto labeler = MakeLabeler(f, classical ? "classical" : "labels");
  std::vector<ms::LabeledPoints> labeled(f.pairs.size());
  for (std::size_t k = 0; k < f.pairs.size(); ++k)
    labeler->Label(f.pairs[k].data, *f.pairs[k].data.points_body, ImageOf(f.pairs[k], classical),
                   Up(f.pairs[k]), &labeled[k]);
  std::size_t voxels = 0;
  for (auto _ : state) {
    state.PauseTiming();
    ms::SemanticVoxelMap map = MakeMap(f);
    state.ResumeTiming();
    for (std::size_t k = 0; k < f.pairs.size(); ++k)
      Fuse(labeled[k], f.pairs[k].T_world_body, &map);
    voxels = map.size();
    benchmark::DoNotOptimize(voxels);
  }
  SetPerPair(state, f.pairs.size());
  state.counters["voxels"] = static_cast<double>(voxels);
}

// (a) + (b), each pair also timed alone (wall): median, 99th percentile and worst.
void BM_LabelAndFusePerPair(benchmark::State& state, bool classical) {
  const SemanticFlight& f = Flight();
  if (!Usable(f, classical, state)) return;
  auto labeler = MakeLabeler(f, classical ? "classical" : "labels");
  ms::LabeledPoints out;
  std::vector<double> ms_per_pair;
  std::size_t voxels = 0;
  for (auto _ : state) {
    state.PauseTiming();
    ms::SemanticVoxelMap map = MakeMap(f);
    state.ResumeTiming();
    for (const SemanticPair& p : f.pairs) {
      const auto start = std::chrono::steady_clock::now();
      labeler->Label(p.data, *p.data.points_body, ImageOf(p, classical), Up(p), &out);
      Fuse(out, p.T_world_body, &map);
      ms_per_pair.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
    }
    voxels = map.size();
  }
  SetPerPair(state, f.pairs.size());
  state.counters["voxels"] = static_cast<double>(voxels);
  if (ms_per_pair.empty()) return;
  std::sort(ms_per_pair.begin(), ms_per_pair.end());
  const auto at = [&](double q) {
    return ms_per_pair[static_cast<std::size_t>(q * static_cast<double>(ms_per_pair.size() - 1))];
  };
  state.counters["p50_ms"] = at(0.5);
  state.counters["p99_ms"] = at(0.99);
  state.counters["max_ms"] = ms_per_pair.back();
}

BENCHMARK_CAPTURE(BM_LabelPerPair, labels, false)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_FusePerPair, labels, false)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_LabelAndFusePerPair, labels, false)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(BM_LabelPerPair, classical, true)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_FusePerPair, classical, true)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_LabelAndFusePerPair, classical, true)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace
}  // namespace fieldslam::bench

BENCHMARK_MAIN();
