#include "eval/label_voxels.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <variant>
#include <vector>

#include "core/error.hpp"
#include "io/asl_streams.hpp"
#include "io/dataset.hpp"
#include "io/file_bytes.hpp"

namespace fieldslam::eval {
namespace {

namespace fs = std::filesystem;

// The body pose of `t` (ns), interpolated between the trajectory's rows.
class Placement {
 public:
  explicit Placement(const io::TrajectoryTable& t) {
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

}  // namespace

std::uint64_t LabelVoxels::Key(const Eigen::Vector3d& p) const {
  const double inv = 1.0 / voxel_m_;
  const auto axis = [inv](double v) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) + (1 << 20)) &
           ((1u << 21) - 1);
  };
  return (axis(p.x()) << 42) | (axis(p.y()) << 21) | axis(p.z());
}

LabelVoxels::LabelVoxels(const std::string& dataset, const io::TrajectoryTable& placement,
                         double voxel_m, const core::LoggerPtr& logger)
    : voxel_m_(voxel_m) {
  if (!(voxel_m > 0.0)) core::ThrowInvalidArgument("label voxels: voxel_m must be > 0");
  const fs::path root(dataset);
  const fs::path mav0 = fs::exists(root / "mav0") ? root / "mav0" : root;
  const fs::path top = fs::exists(root / "mav0") ? root : root.parent_path();
  const fs::path labels = top / "ground_truth" / "lidar_labels";
  if (!fs::is_directory(labels))
    core::ThrowNotFound(labels.string(), "no per-point labels (sim.output.write_point_labels)");
  const Placement poses(placement);
  const io::DatasetInfo info = io::InspectDataset(dataset);
  const auto T_body_lidar = info.calibration.BodySensor("lidar0");
  if (!T_body_lidar)
    core::ThrowNotFound((mav0 / "lidar0" / "sensor.yaml").string(), "no LiDAR extrinsics (T_BS)");
  auto scans = io::OpenAslLidarStream((mav0 / "lidar0" / "data.csv").string(),
                                      (mav0 / "lidar0" / "data").string(), logger);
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
        valid = poses.At(scan.stamp_ns + p.time_offset_ns, &T_world_body);
        T_world_lidar = T_world_body * *T_body_lidar;
        cached_t = p.time_offset_ns;
        cached = true;
      }
      if (!valid) continue;
      std::uint32_t label = 0;
      std::memcpy(&label, bytes.data() + 4 * i, 4);
      if (label >= kMaxClasses) continue;
      Stored& c =
          grid_.try_emplace(Key(T_world_lidar * p.position.cast<double>()), Stored{}).first->second;
      if (c[label] < 0xffff) ++c[label];
      ++points_;
    }
  }
}

std::optional<LabelVoxels::Counts> LabelVoxels::Around(const Eigen::Vector3d& p) const {
  Counts sum{};
  if (const auto it = grid_.find(Key(p)); it != grid_.end()) {
    std::copy(it->second.begin(), it->second.end(), sum.begin());
    return sum;
  }
  bool found = false;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const auto it = grid_.find(Key(p + voxel_m_ * Eigen::Vector3d(dx, dy, dz)));
        if (it == grid_.end()) continue;
        for (int c = 0; c < kMaxClasses; ++c) sum[c] += it->second[c];
        found = true;
      }
  if (!found) return std::nullopt;
  return sum;
}

}  // namespace fieldslam::eval
