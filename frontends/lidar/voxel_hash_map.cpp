#include "frontends/lidar/voxel_hash_map.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace fieldslam::frontends::lidar {

VoxelHashMap::VoxelHashMap(double voxel_size_m, int max_points_per_voxel)
    : voxel_size_(voxel_size_m),
      inv_voxel_size_(1.0 / voxel_size_m),
      max_points_(max_points_per_voxel) {
  if (!(voxel_size_m > 0.0) || max_points_per_voxel < 1 || max_points_per_voxel > 255) {
    core::ThrowInvalidArgument(
        "VoxelHashMap: voxel size must be > 0 and points per voxel in "
        "[1, 255]");
  }
  min_point_distance2_ =
      static_cast<float>(voxel_size_m * voxel_size_m / static_cast<double>(max_points_));
}

void VoxelHashMap::AddPoints(const std::vector<Eigen::Vector3d>& points_map,
                             std::vector<Eigen::Vector3d>* accepted) {
  const std::size_t max_points = static_cast<std::size_t>(max_points_);
  for (const Eigen::Vector3d& p : points_map) {
    const VoxelKey key = PackVoxel(VoxelCoordinates(p, inv_voxel_size_));
    const auto [voxel, inserted] = index_.Insert(key, static_cast<std::uint32_t>(counts_.size()));
    const Eigen::Vector3f pf = p.cast<float>();
    if (inserted) {
      counts_.push_back(0);
      keys_.push_back(key);
      normals_.push_back(Eigen::Vector3f::Zero());
      means_.push_back(Eigen::Vector3f::Zero());
      dirty_.push_back(0);
      points_.resize(points_.size() + max_points);
    }
    std::uint8_t& count = counts_[voxel];
    if (count >= max_points) continue;
    const Eigen::Vector3f* begin = &points_[voxel * max_points];
    const bool too_close = std::any_of(begin, begin + count, [&](const Eigen::Vector3f& q) {
      return (q - pf).squaredNorm() < min_point_distance2_;
    });
    if (too_close) continue;
    points_[voxel * max_points + count] = pf;
    ++count;
    if (dirty_[voxel] == 0) {
      dirty_[voxel] = 1;
      touched_.push_back(voxel);
    }
    if (accepted != nullptr) accepted->push_back(p);
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, touched_.size(), 256),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        UpdateNormal(touched_[i]);
                      }
                    });
  for (const std::uint32_t v : touched_) dirty_[v] = 0;
  touched_.clear();
}

void VoxelHashMap::UpdateNormal(std::size_t voxel) {
  const int n = counts_[voxel];
  normals_[voxel].setZero();
  if (n < 4) return;
  const Eigen::Vector3f* begin = &points_[voxel * static_cast<std::size_t>(max_points_)];
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) mean += begin[i].cast<double>();
  mean /= static_cast<double>(n);
  means_[voxel] = mean.cast<float>();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = begin[i].cast<double>() - mean;
    cov.noalias() += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  const Eigen::Vector3d& l = eig.eigenvalues();  // ascending
  const bool line = line_rejection_ratio_ > 0.0 && l[1] < line_rejection_ratio_ * l[2];
  if (l[0] < 0.1 * l[1] && !line) {
    normals_[voxel] = eig.eigenvectors().col(0).normalized().cast<float>();
  }
}

void VoxelHashMap::RemoveFarFrom(const Eigen::Vector3d& origin_map, double max_distance_m) {
  const std::size_t max_points = static_cast<std::size_t>(max_points_);
  const float max_d2 = static_cast<float>(max_distance_m * max_distance_m);
  const Eigen::Vector3f origin = origin_map.cast<float>();
  std::size_t kept = 0;
  for (std::size_t v = 0; v < counts_.size(); ++v) {
    if (counts_[v] == 0 || (points_[v * max_points] - origin).squaredNorm() >= max_d2) continue;
    if (kept != v) {
      std::copy_n(&points_[v * max_points], counts_[v], &points_[kept * max_points]);
      counts_[kept] = counts_[v];
      keys_[kept] = keys_[v];
      normals_[kept] = normals_[v];
      means_[kept] = means_[v];
    }
    ++kept;
  }
  if (kept == counts_.size()) return;
  counts_.resize(kept);
  keys_.resize(kept);
  normals_.resize(kept);
  means_.resize(kept);
  dirty_.resize(kept);
  points_.resize(kept * max_points);
  index_.Reset(kept);
  for (std::size_t v = 0; v < kept; ++v) index_.Insert(keys_[v], static_cast<std::uint32_t>(v));
}

void VoxelHashMap::Clear() {
  index_.Reset(1024);
  points_.clear();
  counts_.clear();
  keys_.clear();
  normals_.clear();
  means_.clear();
  dirty_.clear();
}

void VoxelHashMap::SearchVoxel(const Eigen::Vector3i& c, const Eigen::Vector3f& q, Neighbor* best,
                               float* best_d2) const {
  const std::uint32_t v = index_.Find(PackVoxel(c));
  if (v == VoxelIndex::kNotFound) return;
  const Eigen::Vector3f* begin = &points_[static_cast<std::size_t>(v) * max_points_];
  // The nearest of the voxel's points first, the result written once: a loop the compiler
  // keeps in registers (the first of equal distances wins, as before).
  float nearest = *best_d2;
  int at = -1;
  const int n = counts_[v];
  for (int i = 0; i < n; ++i) {
    const float d2 = (begin[i] - q).squaredNorm();
    if (d2 < nearest) {
      nearest = d2;
      at = i;
    }
  }
  if (at < 0) return;
  *best_d2 = nearest;
  best->voxel = v;
  best->point = begin[at].cast<double>();
  best->found = true;
}

Neighbor VoxelHashMap::ClosestNeighbor(const Eigen::Vector3d& query_map,
                                       double max_distance_m) const {
  Neighbor best;
  if (counts_.empty()) return best;
  float best_d2 = static_cast<float>(max_distance_m * max_distance_m);
  const Eigen::Vector3f q = query_map.cast<float>();
  const Eigen::Vector3d scaled = query_map * inv_voxel_size_;
  const Eigen::Vector3i c(static_cast<int>(std::floor(scaled.x())),
                          static_cast<int>(std::floor(scaled.y())),
                          static_cast<int>(std::floor(scaled.z())));
  const Eigen::Vector3d frac = scaled - c.cast<double>();  // position in the voxel, 0..1
  // The query's own voxel first; then a neighbour only when its box is nearer than the best
  // point so far (no point inside it can be closer). The box is shrunk by 1 mm: points are
  // stored as float and may sit that far outside the voxel their double coordinates chose.
  SearchVoxel(c, q, &best, &best_d2);
  const auto search_if_nearer = [&](const Eigen::Vector3i& offset) {
    double box2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      if (offset[a] == 0) continue;
      const double gap = (offset[a] > 0 ? 1.0 - frac[a] : frac[a]) * voxel_size_ - 1e-3;
      if (gap > 0.0) box2 += gap * gap;
    }
    if (box2 >= static_cast<double>(best_d2)) return;
    SearchVoxel(c + offset, q, &best, &best_d2);
  };
  if (octant_only_ || max_distance_m <= 0.5 * voxel_size_) {
    // The 2x2x2 block on the side of the voxel the query is in: exact within half a voxel.
    Eigen::Vector3i lo = Eigen::Vector3i::Zero();
    for (int a = 0; a < 3; ++a) {
      if (frac[a] < 0.5) lo[a] = -1;
    }
    for (int dx = 0; dx < 2; ++dx) {
      for (int dy = 0; dy < 2; ++dy) {
        for (int dz = 0; dz < 2; ++dz) {
          const Eigen::Vector3i offset = lo + Eigen::Vector3i(dx, dy, dz);
          if (!offset.isZero()) search_if_nearer(offset);
        }
      }
    }
  } else {
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const Eigen::Vector3i offset(dx, dy, dz);
          if (!offset.isZero()) search_if_nearer(offset);
        }
      }
    }
  }
  best.distance2 = static_cast<double>(best_d2);
  if (best.found && !normals_[best.voxel].isZero()) {
    best.planar = true;
    best.normal = normals_[best.voxel].cast<double>();
  }
  return best;
}

Neighbor VoxelHashMap::ClosestPlane(const Eigen::Vector3d& query_map, double max_distance_m) const {
  Neighbor best;
  if (counts_.empty()) return best;
  float best_d2 = static_cast<float>(max_distance_m * max_distance_m);
  const Eigen::Vector3f q = query_map.cast<float>();
  const Eigen::Vector3d scaled = query_map * inv_voxel_size_;
  Eigen::Vector3i lo(static_cast<int>(std::floor(scaled.x())),
                     static_cast<int>(std::floor(scaled.y())),
                     static_cast<int>(std::floor(scaled.z())));
  for (int a = 0; a < 3; ++a) {
    if (scaled[a] - static_cast<double>(lo[a]) < 0.5) lo[a] -= 1;
  }
  for (int dx = 0; dx < 2; ++dx) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dz = 0; dz < 2; ++dz) {
        const std::uint32_t v = index_.Find(PackVoxel(lo + Eigen::Vector3i(dx, dy, dz)));
        if (v == VoxelIndex::kNotFound || normals_[v].isZero()) continue;
        const float d2 = (means_[v] - q).squaredNorm();
        if (d2 < best_d2) {
          best_d2 = d2;
          best.voxel = v;
          best.found = true;
        }
      }
    }
  }
  if (best.found) {
    best.point = means_[best.voxel].cast<double>();
    best.normal = normals_[best.voxel].cast<double>();
    best.planar = true;
    best.distance2 = static_cast<double>(best_d2);
  }
  return best;
}

void VoxelHashMap::VoxelPoints(std::uint32_t voxel, std::vector<Eigen::Vector3d>* out) const {
  out->clear();
  if (voxel >= counts_.size()) return;
  const Eigen::Vector3f* begin = &points_[static_cast<std::size_t>(voxel) * max_points_];
  for (int i = 0; i < counts_[voxel]; ++i) out->push_back(begin[i].cast<double>());
}

std::vector<Eigen::Vector3d> VoxelHashMap::Points() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(NumPoints());
  for (std::size_t v = 0; v < counts_.size(); ++v) {
    for (int i = 0; i < counts_[v]; ++i) {
      out.push_back(points_[v * static_cast<std::size_t>(max_points_) + i].cast<double>());
    }
  }
  return out;
}

std::size_t VoxelHashMap::NumPoints() const {
  std::size_t n = 0;
  for (std::uint8_t c : counts_) n += c;
  return n;
}

}  // namespace fieldslam::frontends::lidar
