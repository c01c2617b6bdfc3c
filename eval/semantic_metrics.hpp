#pragma once
/// The semantic map against the simulator's labels (the fire-mitigation paper's evaluation:
/// per-class IoU, fuel IoU above all): the truth is every LiDAR return of the dataset with its
/// class (ground_truth/lidar_labels/<ns>.label, one uint32 per point of lidar0/data/<ns>.pcd),
/// deskewed and placed with a trajectory and voxelized at the map's voxel size, each truth
/// voxel taking the most frequent class of its returns. Each map voxel (semantic_voxels.ply of
/// a run, mappers/semantic) is mapped with `alignment` into the trajectory's frame and scored
/// against the truth voxel it falls in, or, when that one is empty, the returns of its 26
/// neighbours; a voxel with no truth returns around it is not scored (counted). IoU of class c =
/// TP / (TP + FP + FN) over the scored voxels; accuracy = scored voxels whose class is the
/// truth's.
///
/// Two placements answer two questions. With the run's own trajectory (identity alignment) the
/// truth returns sit where the run put its points, so the score is the labeling and fusion
/// alone. With the true trajectory (and the APE alignment) the score also carries the
/// localization error: at 5 cm voxels a few cm of APE moves class boundaries by a voxel.

#include <cstddef>
#include <string>
#include <vector>

#include "core/logger.hpp"
#include "eval/alignment.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::eval {

/// One class's score.
struct SemanticClassScore {
  int id = 0;
  std::string name;
  std::size_t map_voxels = 0;    ///< Scored map voxels of the class.
  std::size_t truth_voxels = 0;  ///< Scored map voxels whose truth is the class.
  std::size_t true_positive = 0;
  double iou = 0.0;  ///< 0..1 (0 when the class is absent from both).
};

/// The score.
struct SemanticScore {
  std::size_t voxels = 0;                   ///< Map voxels.
  std::size_t scored = 0;                   ///< ... with truth returns in or around them.
  std::size_t correct = 0;                  ///< ... whose class is the truth's.
  double accuracy = 0.0;                    ///< correct / scored, 0..1.
  double mean_iou = 0.0;                    ///< Mean IoU over the classes present in map or truth.
  std::vector<SemanticClassScore> classes;  ///< By id (names from `class_names`).
  std::size_t truth_points = 0;             ///< Labeled returns placed.
};

/// Scores `voxels_ply` (world frame of the run) against the truth of `dataset_dir` (a
/// simulator dataset) placed with `placement` (T_world_body over time: the run's trajectory or
/// the true one); `alignment` maps the map into placement's frame. `class_names[id]` names the
/// classes (16 at most are scored). Throws core::Error kNotFound / kInput naming the file when
/// the dataset lacks the labels or the scans; an unreadable scan is skipped with a warning.
SemanticScore ScoreSemanticMap(const std::string& voxels_ply, const std::string& dataset_dir,
                               const io::TrajectoryTable& placement, const Alignment& alignment,
                               double voxel_m, const std::vector<std::string>& class_names,
                               const core::LoggerPtr& logger = core::NullLogger());

}  // namespace fieldslam::eval
