#include "eval/ground_metrics.hpp"

#include "eval/label_voxels.hpp"
#include "io/labeled_cloud_io.hpp"

namespace fieldslam::eval {

std::vector<int> SimulatorGroundClasses() { return {1, 3, 11}; }

GroundScore ScoreGroundClassification(const std::string& classified_ply,
                                      const std::string& dataset_dir,
                                      const io::TrajectoryTable& placement,
                                      const Alignment& alignment, double voxel_m,
                                      const std::vector<int>& ground_classes,
                                      const core::LoggerPtr& logger) {
  const io::LabeledCloud map = io::ReadLabeledPly(classified_ply);
  const LabelVoxels truth(dataset_dir, placement, voxel_m, logger);
  std::vector<bool> is_ground(LabelVoxels::kMaxClasses, false);
  for (const int c : ground_classes)
    if (c >= 0 && c < LabelVoxels::kMaxClasses) is_ground[c] = true;
  GroundScore score;
  score.truth_points = truth.points();
  score.points = map.points.size();
  score.ground_by_class.assign(LabelVoxels::kMaxClasses, 0);
  score.non_ground_by_class.assign(LabelVoxels::kMaxClasses, 0);
  for (std::size_t k = 0; k < map.points.size(); ++k) {
    const Eigen::Vector3d p =
        alignment.scale * (alignment.rotation * map.points[k]) + alignment.translation;
    const auto counts = truth.Around(p);
    if (!counts) continue;
    std::size_t ground = 0, other = 0;
    int top = 0;
    for (int c = 0; c < LabelVoxels::kMaxClasses; ++c) {
      (is_ground[c] ? ground : other) += (*counts)[c];
      if ((*counts)[c] > (*counts)[top]) top = c;
    }
    const bool truth_ground = ground > other;
    const bool map_ground = map.classes[k] == 2;
    ++score.scored;
    score.correct += truth_ground == map_ground ? 1 : 0;
    score.truth_ground += truth_ground ? 1 : 0;
    score.map_ground += map_ground ? 1 : 0;
    score.true_ground += truth_ground && map_ground ? 1 : 0;
    ++(map_ground ? score.ground_by_class : score.non_ground_by_class)[top];
  }
  const auto ratio = [](std::size_t a, std::size_t b) {
    return b ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
  };
  score.accuracy = ratio(score.correct, score.scored);
  score.ground_precision = ratio(score.true_ground, score.map_ground);
  score.ground_recall = ratio(score.true_ground, score.truth_ground);
  return score;
}

}  // namespace fieldslam::eval
