#pragma once
/// The semantic voxel map: a hash of voxels (edge voxel_size_m, axis-aligned in the frame the
/// points are given in), each fusing the labels observed in it, either keeping the label of the
/// most confident observation, or as a Bayesian class distribution: multiplied by the
/// observation's likelihood column P(observed | class) of the confusion matrix, renormalized and
/// clamped to [floor, 1 - floor] (no voxel becomes so sure that later evidence cannot move it).
///
/// The hash is open addressing with linear probing over 64-bit voxel keys (21 bits per axis),
/// the per-voxel state in flat arrays: no allocation per voxel, and Clear() keeps the capacity
/// so a map rebuilt for every write reuses its memory. bench/mappers compares it with OctoMap.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace fieldslam::mappers::semantic {

/// How a voxel fuses its observations.
enum class Fusion { kMaxConfidence, kBayesian };

/// P(observed = o | true = c) for n classes, row c: the observation model of the fusion.
class ConfusionModel {
 public:
  /// Diagonal `accuracy`, the rest spread evenly over the other labeled classes (`none_id`,
  /// the unlabeled class, is never observed; -1 when the table has none).
  static ConfusionModel Uniform(int classes, double accuracy, int none_id);
  /// From a row-major n x n matrix (rows: true class, each row summing to 1 after
  /// normalization). Throws core::Error kConfig when the size is not n x n or a row is not
  /// positive.
  static ConfusionModel FromMatrix(int classes, const std::vector<double>& row_major);

  int classes() const { return n_; }
  /// P(observed | c) for c = 0..n-1 (the likelihood of one observation).
  const float* Column(int observed) const {
    return &by_observed_[static_cast<std::size_t>(observed) * n_];
  }

 private:
  int n_ = 0;
  std::vector<float> by_observed_;  // n x n, [observed][true]
};

/// One voxel as read out.
struct SemanticVoxel {
  Eigen::Vector3d center;          ///< Voxel centre, m.
  int label = 0;                   ///< Most probable (or most confident) class.
  float probability = 0;           ///< Its probability (Bayesian) or confidence (max).
  std::uint32_t observations = 0;  ///< Labeled points fused into it.
};

/// The voxel hash.
class SemanticVoxelMap {
 public:
  /// `none_id`: the unlabeled class, never a voxel's answer (-1: none).
  SemanticVoxelMap(double voxel_size_m, Fusion fusion, ConfusionModel model,
                   double probability_floor, int none_id = -1);

  /// Fuses one labeled point (frame of the map, m): class `label` with `confidence` (max
  /// fusion; the Bayesian fusion uses the confusion model). False (nothing fused) for a point
  /// beyond +-2^20 voxels of the origin on an axis, which the keys cannot hold.
  bool Insert(const Eigen::Vector3f& p, int label, float confidence);
  /// Empties the map, keeping its memory.
  void Clear();
  /// Voxels in the map.
  std::size_t size() const { return keys_.size(); }
  /// The voxel holding `p`, or false.
  bool Query(const Eigen::Vector3f& p, SemanticVoxel* out) const;
  /// Every voxel, in insertion order (deterministic).
  std::vector<SemanticVoxel> Voxels() const;
  /// Bytes held (table and state).
  std::size_t MemoryBytes() const;
  double voxel_size() const { return voxel_; }

 private:
  std::uint64_t KeyOf(const Eigen::Vector3f& p) const;
  std::size_t Find(std::uint64_t key) const;  // slot index (empty slot when absent)
  void Grow();
  SemanticVoxel Read(std::size_t index) const;

  double voxel_;
  float inv_voxel_;
  Fusion fusion_;
  ConfusionModel model_;
  int n_;
  float floor_;
  int none_;
  std::vector<std::uint64_t> slot_keys_;   // kEmpty or key
  std::vector<std::uint32_t> slot_index_;  // index into the per-voxel arrays
  std::vector<std::uint64_t> keys_;        // per voxel, insertion order
  std::vector<std::uint32_t> counts_;      // per voxel
  std::vector<float> state_;  // Bayesian: n probabilities per voxel; max: label, confidence
};

}  // namespace fieldslam::mappers::semantic
