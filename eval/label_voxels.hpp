#pragma once
/// The simulator's per-point labels as a truth volume: every LiDAR return of a dataset with its
/// class (ground_truth/lidar_labels/<ns>.label, one uint32 per point of lidar0/data/<ns>.pcd),
/// placed at its firing time with a trajectory (T_world_body, interpolated) and the LiDAR
/// extrinsics, counted per class in voxels of a chosen edge (the grid of floor(p / voxel_m), the
/// one the mappers voxelize on). The semantic and the terrain layer's scores look up their map
/// points in it.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>

#include "core/logger.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::eval {

/// Labeled returns counted per class in voxels.
class LabelVoxels {
 public:
  static constexpr int kMaxClasses = 16;                  ///< Class ids 0..15 are counted.
  using Counts = std::array<std::uint32_t, kMaxClasses>;  ///< Returns per class.

  /// Places the labeled returns of `dataset_dir` (a simulator dataset) with `placement` in
  /// voxels of `voxel_m`. Throws core::Error kNotFound / kInput naming the file when the dataset
  /// lacks the labels, the scans or the LiDAR extrinsics, or a label file does not match its
  /// scan; an unreadable scan is skipped with a warning through `logger`.
  LabelVoxels(const std::string& dataset_dir, const io::TrajectoryTable& placement, double voxel_m,
              const core::LoggerPtr& logger = core::NullLogger());

  /// The counts of the voxel holding `p`, or when it is empty the sum over its 26 neighbours;
  /// nullopt when none of them holds a return.
  std::optional<Counts> Around(const Eigen::Vector3d& p) const;

  /// Labeled returns placed (returns outside the placement's time span are not).
  std::size_t points() const { return points_; }

 private:
  using Stored = std::array<std::uint16_t, kMaxClasses>;  // saturating: 32 bytes a voxel
  std::uint64_t Key(const Eigen::Vector3d& p) const;

  double voxel_m_ = 0.0;
  std::unordered_map<std::uint64_t, Stored> grid_;
  std::size_t points_ = 0;
};

}  // namespace fieldslam::eval
