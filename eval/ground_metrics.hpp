#pragma once
/// The terrain layer's ground / non-ground split against the simulator's labels: each point of
/// terrain_classified.ply (ASPRS class 2 ground, anything else non-ground; mappers/terrain) is
/// mapped with `alignment` into the placement's frame and looked up in the labeled returns
/// (eval/label_voxels.hpp, voxels of the mapper's keyframe_voxel_m, so a map point, the centroid
/// of its voxel, falls in the voxel of the returns it was made of). The truth is "ground" when
/// the returns of the true ground classes outnumber the others there. Accuracy = scored points
/// whose class agrees with the truth; points with no labeled return in or around their voxel
/// are not scored (counted).

#include <cstddef>
#include <string>
#include <vector>

#include "core/logger.hpp"
#include "eval/alignment.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::eval {

/// The simulator's classes that are the ground surface: 1 ground (terrain, bank top, soil),
/// 3 bank slope, 11 dry canal bed (docs/SIMULATOR.md).
std::vector<int> SimulatorGroundClasses();

/// The score of one classified cloud.
struct GroundScore {
  std::size_t points = 0;         ///< Points of the cloud.
  std::size_t scored = 0;         ///< ... with labeled returns in or around their voxel.
  std::size_t correct = 0;        ///< ... whose class is the truth's.
  std::size_t truth_ground = 0;   ///< Scored points whose truth is ground.
  std::size_t map_ground = 0;     ///< Scored points the map calls ground.
  std::size_t true_ground = 0;    ///< Scored points that are ground in both.
  double accuracy = 0.0;          ///< correct / scored, 0..1.
  double ground_precision = 0.0;  ///< true_ground / map_ground, 0..1.
  double ground_recall = 0.0;     ///< true_ground / truth_ground, 0..1.
  std::size_t truth_points = 0;   ///< Labeled returns placed.
  /// Scored points per true class (index = class id) that the map calls ground / non-ground.
  std::vector<std::size_t> ground_by_class, non_ground_by_class;
};

/// Scores `classified_ply` (world frame of the run) against the labeled returns of
/// `dataset_dir` placed with `placement` in voxels of `voxel_m`; `ground_classes` are the true
/// ground class ids. Throws core::Error as LabelVoxels and io::ReadLabeledPly do.
GroundScore ScoreGroundClassification(const std::string& classified_ply,
                                      const std::string& dataset_dir,
                                      const io::TrajectoryTable& placement,
                                      const Alignment& alignment, double voxel_m,
                                      const std::vector<int>& ground_classes,
                                      const core::LoggerPtr& logger = core::NullLogger());

}  // namespace fieldslam::eval
