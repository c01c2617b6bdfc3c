#include "eval/semantic_metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unordered_map>

#include "core/error.hpp"
#include "io/asl_streams.hpp"
#include "io/dataset.hpp"
#include "io/file_bytes.hpp"
#include "io/labeled_cloud_io.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::eval {
namespace {

namespace fs = std::filesystem;
constexpr int kMaxClasses = 16;
using Counts = std::array<std::uint16_t, kMaxClasses>;  // saturating: 32 bytes a truth voxel

std::uint64_t Key(const Eigen::Vector3d& p, double inv) {
  const auto axis = [inv](double v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) + (1 << 20)) &
           ((1u << 21) - 1);
  };
  return (axis(p.x()) << 42) | (axis(p.y()) << 21) | axis(p.z());
}

// The true body pose at `t` (ns), interpolated between the reference's rows.
class TruePoses {
 public:
  explicit TruePoses(const io::TrajectoryTable& t) {
    for (std::size_t i = 0; i < t.size(); ++i) {
      const Eigen::Matrix3d R = t.poses[i].leftCols<3>();
      poses_.emplace_back(Eigen::Quaterniond(R), t.poses[i].col(3));
      stamps_.push_back(t.stamps_ns.empty() ? core::FromSeconds(t.stamps_s[i]) : t.stamps_ns[i]);
    }
  }
  bool At(core::Timestamp t, core::SE3* out) const {
    if (stamps_.empty() || t < stamps_.front() || t > stamps_.back()) return false;
    const auto it = std::upper_bound(stamps_.begin(), stamps_.end(), t);
    const std::size_t j = std::min<std::size_t>(it - stamps_.begin(), stamps_.size() - 1);
    const std::size_t i = j == 0 ? 0 : j - 1;
    const double span = static_cast<double>(stamps_[j] - stamps_[i]);
    const double s = span > 0 ? static_cast<double>(t - stamps_[i]) / span : 0.0;
    *out = core::Interpolate(poses_[i], poses_[j], s);
    return true;
  }

 private:
  std::vector<core::SE3> poses_;
  std::vector<core::Timestamp> stamps_;
};

std::unordered_map<std::uint64_t, Counts> TruthVoxels(const std::string& dataset,
                                                      const io::TrajectoryTable& placement,
                                                      double voxel_m, std::size_t* points,
                                                      const core::LoggerPtr& logger) {
  const fs::path root(dataset);
  const fs::path mav0 = fs::exists(root / "mav0") ? root / "mav0" : root;
  const fs::path top = fs::exists(root / "mav0") ? root : root.parent_path();
  const fs::path labels = top / "ground_truth" / "lidar_labels";
  if (!fs::is_directory(labels))
    core::ThrowNotFound(labels.string(), "no per-point labels (sim.output.write_point_labels)");
  const TruePoses truth(placement);
  const io::DatasetInfo info = io::InspectDataset(dataset);
  const auto T_body_lidar = info.calibration.BodySensor("lidar0");
  if (!T_body_lidar)
    core::ThrowNotFound((mav0 / "lidar0" / "sensor.yaml").string(), "no LiDAR extrinsics (T_BS)");
  auto scans = io::OpenAslLidarStream((mav0 / "lidar0" / "data.csv").string(),
                                      (mav0 / "lidar0" / "data").string(), logger);
  std::unordered_map<std::uint64_t, Counts> grid;
  const double inv = 1.0 / voxel_m;
  *points = 0;
  while (scans->PeekStamp()) {
    const auto m = scans->Take();
    if (!m) continue;  // an unreadable scan (the stream warned through `logger`)
    const auto& scan = *std::get<std::shared_ptr<const core::LidarScan>>(*m);
    const fs::path label_file = labels / (std::to_string(scan.stamp_ns) + ".label");
    const std::string bytes = io::ReadFileBytes(label_file.string());
    if (bytes.size() != scan.points.size() * sizeof(std::uint32_t))
      core::ThrowInput(label_file.string(), std::nullopt,
                       std::to_string(bytes.size() / 4) + " labels for " +
                           std::to_string(scan.points.size()) + " points of the scan");
    std::int32_t cached_t = 0;
    bool cached = false;
    bool valid = false;
    core::SE3 T_world_lidar;
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      const core::LidarPoint& p = scan.points[i];
      if (!cached || p.time_offset_ns != cached_t) {
        core::SE3 T_world_body;
        valid = truth.At(scan.stamp_ns + p.time_offset_ns, &T_world_body);
        T_world_lidar = T_world_body * *T_body_lidar;
        cached_t = p.time_offset_ns;
        cached = true;
      }
      if (!valid) continue;
      std::uint32_t label = 0;
      std::memcpy(&label, bytes.data() + 4 * i, 4);
      if (label >= kMaxClasses) continue;
      Counts& c = grid.try_emplace(Key(T_world_lidar * p.position.cast<double>(), inv), Counts{})
                      .first->second;
      if (c[label] < 0xffff) ++c[label];
      ++*points;
    }
  }
  return grid;
}

}  // namespace

SemanticScore ScoreSemanticMap(const std::string& voxels_ply, const std::string& dataset_dir,
                               const io::TrajectoryTable& placement, const Alignment& alignment,
                               double voxel_m, const std::vector<std::string>& class_names,
                               const core::LoggerPtr& logger) {
  const io::LabeledCloud map = io::ReadLabeledPly(voxels_ply);
  SemanticScore score;
  const auto grid = TruthVoxels(dataset_dir, placement, voxel_m, &score.truth_points, logger);
  const int n = std::min<int>(kMaxClasses, static_cast<int>(class_names.size()));
  std::vector<std::size_t> tp(n, 0), in_map(n, 0), in_truth(n, 0);
  const double inv = 1.0 / voxel_m;
  score.voxels = map.points.size();
  for (std::size_t k = 0; k < map.points.size(); ++k) {
    const Eigen::Vector3d p =
        alignment.scale * (alignment.rotation * map.points[k]) + alignment.translation;
    std::array<std::uint32_t, kMaxClasses> sum{};
    bool found = false;
    if (const auto it = grid.find(Key(p, inv)); it != grid.end()) {
      std::copy(it->second.begin(), it->second.end(), sum.begin());
      found = true;
    } else {
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const auto it = grid.find(Key(p + voxel_m * Eigen::Vector3d(dx, dy, dz), inv));
            if (it == grid.end()) continue;
            for (int c = 0; c < kMaxClasses; ++c) sum[c] += it->second[c];
            found = true;
          }
    }
    if (!found) continue;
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
