#include "eval/semantic_metrics.hpp"

#include <algorithm>

#include "eval/label_voxels.hpp"
#include "io/labeled_cloud_io.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::eval {
namespace {

constexpr int kMaxClasses = LabelVoxels::kMaxClasses;

}  // namespace

SemanticScore ScoreSemanticMap(const std::string& voxels_ply, const std::string& dataset_dir,
                               const io::TrajectoryTable& placement, const Alignment& alignment,
                               double voxel_m, const std::vector<std::string>& class_names,
                               const core::LoggerPtr& logger) {
  const io::LabeledCloud map = io::ReadLabeledPly(voxels_ply);
  SemanticScore score;
  const LabelVoxels truth_voxels(dataset_dir, placement, voxel_m, logger);
  score.truth_points = truth_voxels.points();
  const int n = std::min<int>(kMaxClasses, static_cast<int>(class_names.size()));
  std::vector<std::size_t> tp(n, 0), in_map(n, 0), in_truth(n, 0);
  score.voxels = map.points.size();
  for (std::size_t k = 0; k < map.points.size(); ++k) {
    const Eigen::Vector3d p =
        alignment.scale * (alignment.rotation * map.points[k]) + alignment.translation;
    const auto around = truth_voxels.Around(p);
    if (!around) continue;
    const LabelVoxels::Counts& sum = *around;
    const int truth = static_cast<int>(std::max_element(sum.begin(), sum.end()) - sum.begin());
    const int label = map.classes[k];
    ++score.scored;
    if (label == truth) ++score.correct;
    if (label < n) ++in_map[label];
    if (truth < n) ++in_truth[truth];
    if (label == truth && label < n) ++tp[label];
  }
  score.accuracy =
      score.scored ? static_cast<double>(score.correct) / static_cast<double>(score.scored) : 0.0;
  int present = 0;
  double iou_sum = 0.0;
  for (int c = 0; c < n; ++c) {
    SemanticClassScore s;
    s.id = c;
    s.name = class_names[c];
    s.map_voxels = in_map[c];
    s.truth_voxels = in_truth[c];
    s.true_positive = tp[c];
    const std::size_t uni = in_map[c] + in_truth[c] - tp[c];
    s.iou = uni ? static_cast<double>(tp[c]) / static_cast<double>(uni) : 0.0;
    if (uni) {
      ++present;
      iou_sum += s.iou;
    }
    score.classes.push_back(s);
  }
  score.mean_iou = present ? iou_sum / static_cast<double>(present) : 0.0;
  return score;
}

}  // namespace fieldslam::eval
