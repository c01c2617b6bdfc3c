#include "mappers/semantic/semantic_voxel_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace fieldslam::mappers::semantic {
namespace {

constexpr std::uint64_t kEmpty = std::numeric_limits<std::uint64_t>::max();
constexpr std::int64_t kBias = 1 << 20;
constexpr std::uint64_t kAxisMask = (1u << 21) - 1;

std::size_t Hash(std::uint64_t key) {
  // SplitMix64's finalizer: neighbouring voxels land far apart.
  key ^= key >> 30;
  key *= 0xbf58476d1ce4e5b9ULL;
  key ^= key >> 27;
  key *= 0x94d049bb133111ebULL;
  key ^= key >> 31;
  return static_cast<std::size_t>(key);
}

[[noreturn]] void ConfigError(const std::string& message) {
  throw core::Error(core::ErrorKind::kConfig, core::ErrorLocation{}, "semantic: " + message);
}

}  // namespace

ConfusionModel ConfusionModel::Uniform(int classes, double accuracy, int none_id) {
  ConfusionModel m;
  m.n_ = classes;
  m.by_observed_.assign(static_cast<std::size_t>(classes) * classes, 0.0f);
  const int labeled = classes - (none_id >= 0 ? 1 : 0);
  const double other = labeled > 1 ? (1.0 - accuracy) / (labeled - 1) : 0.0;
  for (int c = 0; c < classes; ++c) {
    for (int o = 0; o < classes; ++o) {
      double p = 0.0;
      if (o == none_id) {
        p = 0.0;  // never observed: an unlabeled pixel labels nothing
      } else if (c == none_id) {
        p = 1.0 / labeled;
      } else {
        p = o == c ? accuracy : other;
      }
      m.by_observed_[static_cast<std::size_t>(o) * classes + c] = static_cast<float>(p);
    }
  }
  return m;
}

ConfusionModel ConfusionModel::FromMatrix(int classes, const std::vector<double>& row_major) {
  if (row_major.size() != static_cast<std::size_t>(classes) * classes)
    ConfigError("confusion_matrix has " + std::to_string(row_major.size()) +
                " values; the class table has " + std::to_string(classes) + " classes, so " +
                std::to_string(classes * classes) + " (row = true class) are expected");
  ConfusionModel m;
  m.n_ = classes;
  m.by_observed_.assign(row_major.size(), 0.0f);
  for (int c = 0; c < classes; ++c) {
    double sum = 0.0;
    for (int o = 0; o < classes; ++o) {
      const double v = row_major[static_cast<std::size_t>(c) * classes + o];
      if (!std::isfinite(v) || v < 0.0)
        ConfigError("confusion_matrix row " + std::to_string(c) +
                    " has a negative or "
                    "non-finite value");
      sum += v;
    }
    if (sum <= 0.0) ConfigError("confusion_matrix row " + std::to_string(c) + " sums to 0");
    for (int o = 0; o < classes; ++o)
      m.by_observed_[static_cast<std::size_t>(o) * classes + c] =
          static_cast<float>(row_major[static_cast<std::size_t>(c) * classes + o] / sum);
  }
  return m;
}

SemanticVoxelMap::SemanticVoxelMap(double voxel_size_m, Fusion fusion, ConfusionModel model,
                                   double probability_floor, int none_id)
    : voxel_(voxel_size_m),
      inv_voxel_(static_cast<float>(1.0 / voxel_size_m)),
      fusion_(fusion),
      model_(std::move(model)),
      n_(model_.classes()),
      floor_(static_cast<float>(probability_floor)),
      none_(none_id) {
  slot_keys_.assign(1 << 12, kEmpty);
  slot_index_.assign(1 << 12, 0);
}

std::uint64_t SemanticVoxelMap::KeyOf(const Eigen::Vector3f& p) const {
  const auto axis = [this](float v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv_voxel_)) +
                                      kBias) &
           kAxisMask;
  };
  return (axis(p.x()) << 42) | (axis(p.y()) << 21) | axis(p.z());
}

std::size_t SemanticVoxelMap::Find(std::uint64_t key) const {
  const std::size_t mask = slot_keys_.size() - 1;
  std::size_t s = Hash(key) & mask;
  while (slot_keys_[s] != kEmpty && slot_keys_[s] != key) s = (s + 1) & mask;
  return s;
}

void SemanticVoxelMap::Grow() {
  const std::size_t capacity = slot_keys_.size() * 2;
  slot_keys_.assign(capacity, kEmpty);
  slot_index_.assign(capacity, 0);
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    const std::size_t s = Find(keys_[i]);
    slot_keys_[s] = keys_[i];
    slot_index_[s] = static_cast<std::uint32_t>(i);
  }
}

bool SemanticVoxelMap::Insert(const Eigen::Vector3f& p, int label, float confidence) {
  if (label < 0 || label >= n_) return false;
  const float limit = static_cast<float>(kBias - 1) / inv_voxel_;
  if (!(std::abs(p.x()) < limit && std::abs(p.y()) < limit && std::abs(p.z()) < limit))
    return false;
  const std::uint64_t key = KeyOf(p);
  std::size_t s = Find(key);
  const std::size_t per = fusion_ == Fusion::kBayesian ? static_cast<std::size_t>(n_) : 2;
  if (slot_keys_[s] == kEmpty) {
    if (2 * (keys_.size() + 1) > slot_keys_.size()) {
      Grow();
      s = Find(key);
    }
    slot_keys_[s] = key;
    slot_index_[s] = static_cast<std::uint32_t>(keys_.size());
    keys_.push_back(key);
    counts_.push_back(0);
    if (fusion_ == Fusion::kBayesian) {
      state_.resize(state_.size() + per, 1.0f / static_cast<float>(n_));
    } else {
      state_.push_back(static_cast<float>(label));
      state_.push_back(-1.0f);
    }
  }
  const std::size_t i = slot_index_[s];
  ++counts_[i];
  float* st = &state_[i * per];
  if (fusion_ == Fusion::kMaxConfidence) {
    if (confidence > st[1]) {
      st[0] = static_cast<float>(label);
      st[1] = confidence;
    }
    return true;
  }
  const float* like = model_.Column(label);
  float sum = 0.0f;
  for (int c = 0; c < n_; ++c) sum += (st[c] *= like[c]);
  if (!(sum > 0.0f)) {  // impossible observation under the model: restart from it
    for (int c = 0; c < n_; ++c) sum += (st[c] = like[c] + 1e-6f);
  }
  const float inv = 1.0f / sum;
  float clamped = 0.0f;
  for (int c = 0; c < n_; ++c) clamped += (st[c] = std::clamp(st[c] * inv, floor_, 1.0f - floor_));
  const float renorm = 1.0f / clamped;
  for (int c = 0; c < n_; ++c) st[c] *= renorm;
  return true;
}

void SemanticVoxelMap::Clear() {
  std::fill(slot_keys_.begin(), slot_keys_.end(), kEmpty);
  keys_.clear();
  counts_.clear();
  state_.clear();
}

SemanticVoxel SemanticVoxelMap::Read(std::size_t i) const {
  SemanticVoxel v;
  const std::uint64_t key = keys_[i];
  const auto axis = [&](int shift) {
    return static_cast<double>(static_cast<std::int64_t>((key >> shift) & kAxisMask) - kBias);
  };
  v.center =
      (Eigen::Vector3d(axis(42), axis(21), axis(0)) + Eigen::Vector3d::Constant(0.5)) * voxel_;
  v.observations = counts_[i];
  if (fusion_ == Fusion::kMaxConfidence) {
    v.label = static_cast<int>(state_[2 * i]);
    v.probability = state_[2 * i + 1];
  } else {
    // The unlabeled class is never the answer: a voxel exists because something was seen.
    const float* st = &state_[i * static_cast<std::size_t>(n_)];
    int best = -1;
    for (int c = 0; c < n_; ++c)
      if (c != none_ && (best < 0 || st[c] > st[best])) best = c;
    v.label = best;
    v.probability = st[best];
  }
  return v;
}

bool SemanticVoxelMap::Query(const Eigen::Vector3f& p, SemanticVoxel* out) const {
  const std::size_t s = Find(KeyOf(p));
  if (slot_keys_[s] == kEmpty) return false;
  if (out) *out = Read(slot_index_[s]);
  return true;
}

std::vector<SemanticVoxel> SemanticVoxelMap::Voxels() const {
  std::vector<SemanticVoxel> out;
  out.reserve(keys_.size());
  for (std::size_t i = 0; i < keys_.size(); ++i) out.push_back(Read(i));
  return out;
}

std::size_t SemanticVoxelMap::MemoryBytes() const {
  return slot_keys_.capacity() * sizeof(std::uint64_t) +
         slot_index_.capacity() * sizeof(std::uint32_t) + keys_.capacity() * sizeof(std::uint64_t) +
         counts_.capacity() * sizeof(std::uint32_t) + state_.capacity() * sizeof(float);
}

}  // namespace fieldslam::mappers::semantic
