// A semantic OcTree (OctoMap 1.9) against mappers/semantic's SemanticVoxelMap on the same
// observations in the same order: the labeled points of every (scan, label image) pair of the
// simulated forest flight (bench/mappers/semantic_flight.hpp), in the world frame, 0.05 m
// voxels, both with the Bayesian fusion of the semantic mapper (the default confusion model,
// 12 class probabilities and an observation count per voxel). Timed: inserting the flight
// (points/s), random voxel lookups (OcTree::search against SemanticVoxelMap::Query, each
// returning the voxel's label), and once: memory (memoryUsage() against MemoryBytes(), and the
// heap each really took) and the label agreement over every voxel of the hash; last, the flight
// inserted again into the built maps (the steady state: no new voxels).
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <octomap/OcTreeNode.h>
#include <octomap/OccupancyOcTreeBase.h>

#include <algorithm>
#include <array>
#include <iostream>
#include <random>
#include <vector>

#include "mappers/semantic/semantic_voxel_map.hpp"
#include "semantic_flight.hpp"

namespace fieldslam::bench {
namespace {

namespace ms = mappers::semantic;

constexpr int kClasses = 12;  // the simulator's class table

/// A leaf of the semantic OcTree: occupancy (OcTreeNode) plus the class distribution and the
/// observation count, fused exactly as SemanticVoxelMap::Insert does.
class SemanticOcTreeNode : public octomap::OcTreeNode {
 public:
  SemanticOcTreeNode() { probabilities_.fill(1.0f / kClasses); }
  SemanticOcTreeNode(const SemanticOcTreeNode& rhs)
      : octomap::OcTreeNode(rhs), probabilities_(rhs.probabilities_), count_(rhs.count_) {}
  bool operator==(const SemanticOcTreeNode& rhs) const {
    return rhs.value == value && rhs.probabilities_ == probabilities_;
  }
  void copyData(const SemanticOcTreeNode& from) {
    octomap::OcTreeNode::copyData(from);
    probabilities_ = from.probabilities_;
    count_ = from.count_;
  }
  /// The Bayesian update with the likelihood column `like` (P(observed | class)), clamped.
  void Fuse(const float* like, float floor) {
    ++count_;
    float* st = probabilities_.data();
    float sum = 0.0f;
    for (int c = 0; c < kClasses; ++c) sum += (st[c] *= like[c]);
    if (!(sum > 0.0f)) {
      for (int c = 0; c < kClasses; ++c) sum += (st[c] = like[c] + 1e-6f);
    }
    const float inv = 1.0f / sum;
    float clamped = 0.0f;
    for (int c = 0; c < kClasses; ++c)
      clamped += (st[c] = std::clamp(st[c] * inv, floor, 1.0f - floor));
    const float renorm = 1.0f / clamped;
    for (int c = 0; c < kClasses; ++c) st[c] *= renorm;
  }
  /// The most probable class other than `none`.
  int Label(int none) const {
    int best = -1;
    for (int c = 0; c < kClasses; ++c)
      if (c != none && (best < 0 || probabilities_[c] > probabilities_[best])) best = c;
    return best;
  }
  std::uint32_t count() const { return count_; }
  std::istream& readData(std::istream& s) {
    s.read(reinterpret_cast<char*>(&value), sizeof(value));
    s.read(reinterpret_cast<char*>(probabilities_.data()), sizeof(probabilities_));
    s.read(reinterpret_cast<char*>(&count_), sizeof(count_));
    return s;
  }
  std::ostream& writeData(std::ostream& s) const {
    s.write(reinterpret_cast<const char*>(&value), sizeof(value));
    s.write(reinterpret_cast<const char*>(probabilities_.data()), sizeof(probabilities_));
    s.write(reinterpret_cast<const char*>(&count_), sizeof(count_));
    return s;
  }

 private:
  std::array<float, kClasses> probabilities_;
  std::uint32_t count_ = 0;
};

/// The tree, registered with OctoMap's tree factory like ColorOcTree.
class SemanticOcTree : public octomap::OccupancyOcTreeBase<SemanticOcTreeNode> {
 public:
  explicit SemanticOcTree(double resolution)
      : octomap::OccupancyOcTreeBase<SemanticOcTreeNode>(resolution) {
    member_init_.ensureLinking();
  }
  SemanticOcTree* create() const override { return new SemanticOcTree(resolution); }
  std::string getTreeType() const override { return "SemanticOcTree"; }

 private:
  class StaticMemberInitializer {
   public:
    StaticMemberInitializer() {
      auto* tree = new SemanticOcTree(0.1);
      tree->clearKeyRays();
      octomap::AbstractOcTree::registerTreeType(tree);
    }
    void ensureLinking() {}
  };
  static StaticMemberInitializer member_init_;
};

SemanticOcTree::StaticMemberInitializer SemanticOcTree::member_init_;

/// The flight's labeled points in the world frame, in order.
struct Observations {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint8_t> labels;
  std::vector<float> confidences;
  Eigen::Vector3f min, max;
};

const Observations& Labeled() {
  static const Observations obs = [] {
    const SemanticFlight& f = Flight();
    auto labeler = MakeLabeler(f, "labels");
    Observations o;
    ms::LabeledPoints out;
    for (const SemanticPair& p : f.pairs) {
      const Eigen::Matrix3f R = p.T_world_body.rotation.toRotationMatrix().cast<float>();
      const Eigen::Vector3f t = p.T_world_body.translation.cast<float>();
      labeler->Label(p.data, *p.data.points_body, p.label, R, &out);
      for (std::size_t i = 0; i < out.points.size(); ++i) {
        o.points.push_back(R * out.points[i] + t);
        o.labels.push_back(out.labels[i]);
        o.confidences.push_back(out.confidences[i]);
      }
    }
    o.min = o.max = o.points.front();
    for (const auto& p : o.points) {
      o.min = o.min.cwiseMin(p);
      o.max = o.max.cwiseMax(p);
    }
    return o;
  }();
  return obs;
}

int None() { return Flight().table.none().value_or(-1); }

ms::ConfusionModel Model() {
  return ms::ConfusionModel::Uniform(Flight().table.size(), Flight().options.label_accuracy,
                                     None());
}

ms::SemanticVoxelMap MakeHash() {
  return ms::SemanticVoxelMap(Flight().options.voxel_size_m, ms::Fusion::kBayesian, Model(),
                              Flight().options.probability_floor, None());
}

void InsertAll(ms::SemanticVoxelMap* map) {
  const Observations& o = Labeled();
  for (std::size_t i = 0; i < o.points.size(); ++i)
    map->Insert(o.points[i], o.labels[i], o.confidences[i]);
}

// An occupied hit per point (no ray casting: the hash holds no free space either), lazily (no
// inner-node update or pruning per point; one updateInnerOccupancy at the end), then the fusion.
void InsertAll(const ms::ConfusionModel& model, SemanticOcTree* tree) {
  const Observations& o = Labeled();
  const float floor = static_cast<float>(Flight().options.probability_floor);
  for (std::size_t i = 0; i < o.points.size(); ++i) {
    const Eigen::Vector3f& p = o.points[i];
    const octomap::OcTreeKey key = tree->coordToKey(octomap::point3d(p.x(), p.y(), p.z()));
    SemanticOcTreeNode* node = tree->updateNode(key, true, true);
    node->Fuse(model.Column(o.labels[i]), floor);
  }
  tree->updateInnerOccupancy();
}

std::size_t HeapBytes() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

void SetRate(benchmark::State& state, std::size_t points) {
  state.counters["points"] = static_cast<double>(points);
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(points), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_InsertHash(benchmark::State& state) {
  const Observations& o = Labeled();
  for (auto _ : state) {
    state.PauseTiming();
    auto map = std::make_unique<ms::SemanticVoxelMap>(MakeHash());
    state.ResumeTiming();
    InsertAll(map.get());
    benchmark::DoNotOptimize(map->size());
    state.PauseTiming();
    map.reset();
    state.ResumeTiming();
  }
  SetRate(state, o.points.size());
}

void BM_InsertOcTree(benchmark::State& state) {
  const Observations& o = Labeled();
  const ms::ConfusionModel model = Model();
  for (auto _ : state) {
    state.PauseTiming();
    auto tree = std::make_unique<SemanticOcTree>(Flight().options.voxel_size_m);
    state.ResumeTiming();
    InsertAll(model, tree.get());
    benchmark::DoNotOptimize(tree->size());
    state.PauseTiming();
    tree.reset();
    state.ResumeTiming();
  }
  SetRate(state, o.points.size());
}

struct Built {
  std::unique_ptr<ms::SemanticVoxelMap> hash;
  std::unique_ptr<SemanticOcTree> tree;
  std::size_t hash_heap = 0, tree_heap = 0;
};

const Built& Maps() {
  static const Built built = [] {
    Built b;
    Labeled();
    const ms::ConfusionModel model = Model();
    std::size_t before = HeapBytes();
    b.hash = std::make_unique<ms::SemanticVoxelMap>(MakeHash());
    InsertAll(b.hash.get());
    b.hash_heap = HeapBytes() - before;
    before = HeapBytes();
    b.tree = std::make_unique<SemanticOcTree>(Flight().options.voxel_size_m);
    InsertAll(model, b.tree.get());
    b.tree_heap = HeapBytes() - before;
    return b;
  }();
  return built;
}

// Query points: `hits` = centres of random voxels of the map; else uniform in the flight's box.
std::vector<Eigen::Vector3f> Queries(bool hits) {
  const Built& b = Maps();
  const Observations& o = Labeled();
  std::mt19937 rng(7);
  std::vector<Eigen::Vector3f> q(1 << 20);
  if (hits) {
    const std::vector<ms::SemanticVoxel> voxels = b.hash->Voxels();
    std::uniform_int_distribution<std::size_t> pick(0, voxels.size() - 1);
    for (auto& p : q) p = voxels[pick(rng)].center.cast<float>();
  } else {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (auto& p : q)
      p = o.min + (o.max - o.min).cwiseProduct(Eigen::Vector3f(u(rng), u(rng), u(rng)));
  }
  return q;
}

void SetLookups(benchmark::State& state, std::size_t n, std::size_t found) {
  state.counters["per_lookup"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate |
                                                     benchmark::Counter::kInvert);
  state.counters["found_pct"] = 100.0 * static_cast<double>(found) / static_cast<double>(n);
}

void BM_QueryHash(benchmark::State& state, bool hits) {
  const Built& b = Maps();
  const std::vector<Eigen::Vector3f> q = Queries(hits);
  std::size_t found = 0;
  for (auto _ : state) {
    found = 0;
    long sum = 0;
    ms::SemanticVoxel v;
    for (const auto& p : q)
      if (b.hash->Query(p, &v)) {
        ++found;
        sum += v.label;
      }
    benchmark::DoNotOptimize(sum);
  }
  SetLookups(state, q.size(), found);
}

void BM_QueryOcTree(benchmark::State& state, bool hits) {
  const Built& b = Maps();
  const std::vector<Eigen::Vector3f> q = Queries(hits);
  const int none = None();
  std::size_t found = 0;
  for (auto _ : state) {
    found = 0;
    long sum = 0;
    for (const auto& p : q)
      if (const SemanticOcTreeNode* n = b.tree->search(p.x(), p.y(), p.z())) {
        ++found;
        sum += n->Label(none);
      }
    benchmark::DoNotOptimize(sum);
  }
  SetLookups(state, q.size(), found);
}

// Once: memory, and whether both give the same label (and count) for every voxel of the hash.
void BM_MemoryAndAgreement(benchmark::State& state) {
  const Built& b = Maps();
  const int none = None();
  std::size_t same = 0, same_count = 0, missing = 0;
  const std::vector<ms::SemanticVoxel> voxels = b.hash->Voxels();
  for (auto _ : state) {
    same = same_count = missing = 0;
    for (const auto& v : voxels) {
      const SemanticOcTreeNode* n = b.tree->search(v.center.x(), v.center.y(), v.center.z());
      if (n == nullptr) {
        ++missing;
        continue;
      }
      same += n->Label(none) == v.label ? 1 : 0;
      same_count += n->count() == v.observations ? 1 : 0;
    }
  }
  const double n = static_cast<double>(voxels.size());
  state.counters["points"] = static_cast<double>(Labeled().points.size());
  state.counters["hash_voxels"] = n;
  state.counters["tree_leaves"] = static_cast<double>(b.tree->getNumLeafNodes());
  state.counters["tree_nodes"] = static_cast<double>(b.tree->size());
  state.counters["hash_MemoryBytes"] = static_cast<double>(b.hash->MemoryBytes());
  state.counters["tree_memoryUsage"] = static_cast<double>(b.tree->memoryUsage());
  state.counters["hash_heap"] = static_cast<double>(b.hash_heap);
  state.counters["tree_heap"] = static_cast<double>(b.tree_heap);
  state.counters["label_agree_pct"] = 100.0 * static_cast<double>(same) / n;
  state.counters["count_agree_pct"] = 100.0 * static_cast<double>(same_count) / n;
  state.counters["missing_in_tree"] = static_cast<double>(missing);
}

// The flight inserted again into the maps built above (no new voxel: no growth, no allocation).
void BM_ReinsertHash(benchmark::State& state) {
  const Built& b = Maps();
  for (auto _ : state) InsertAll(b.hash.get());
  SetRate(state, Labeled().points.size());
}

void BM_ReinsertOcTree(benchmark::State& state) {
  const Built& b = Maps();
  const ms::ConfusionModel model = Model();
  for (auto _ : state) InsertAll(model, b.tree.get());
  SetRate(state, Labeled().points.size());
}

BENCHMARK(BM_InsertHash)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_InsertOcTree)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_QueryHash, hits, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_QueryOcTree, hits, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_QueryHash, box, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_QueryOcTree, box, false)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MemoryAndAgreement)->Unit(benchmark::kMillisecond)->Iterations(1);
// Last: they change the maps' probabilities (the same way in both).
BENCHMARK(BM_ReinsertHash)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ReinsertOcTree)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace fieldslam::bench

BENCHMARK_MAIN();
