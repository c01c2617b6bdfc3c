#include "mappers/anchored_mapper.hpp"

#include <cmath>

namespace fieldslam::mappers {

void AnchoredMapper::UpdatePoses(const std::vector<core::KeyframePose>& poses) {
  std::vector<std::int64_t> changed;
  for (const auto& p : poses) {
    if (!p.T_world_body.translation.allFinite() || !p.T_world_body.rotation.coeffs().allFinite()) {
      Warn("non_finite_poses", name() + ": keyframe " + std::to_string(p.id) +
                                   " published with a non-finite pose; ignored");
      continue;
    }
    const auto it = poses_.find(p.id);
    if (it == poses_.end()) {
      poses_[p.id] = p;  // a mailbox keeps the newest revision: the first seen may be any
    } else if (p.revision >= it->second.revision) {
      it->second = p;
    } else {
      continue;  // an older revision arriving late changes nothing
    }
    changed.push_back(p.id);
  }
  counts_.Add("pose_updates", static_cast<double>(changed.size()));
  if (!changed.empty()) OnPosesChanged(changed);
}

const core::KeyframePose* AnchoredMapper::PoseOf(std::int64_t id) const {
  const auto it = poses_.find(id);
  return it == poses_.end() ? nullptr : &it->second;
}

std::optional<std::vector<Eigen::Vector3f>> AnchoredMapper::CleanPoints(
    const core::KeyframeData& data) {
  const std::string what = name() + ": keyframe " + std::to_string(data.keyframe_id) +
                           " (t=" + core::FormatSeconds(data.stamp_ns) + " s)";
  if (!data.points_body || data.points_body->empty()) {
    Warn("empty_scans", what + " has no points; skipped");
    return std::nullopt;
  }
  std::vector<Eigen::Vector3f> out;
  out.reserve(data.points_body->size());
  for (const auto& p : *data.points_body)
    if (p.allFinite()) out.push_back(p);
  const std::size_t bad = data.points_body->size() - out.size();
  if (bad > 0) {
    counts_.Add("non_finite_points", static_cast<double>(bad));
    Warn("scans_with_non_finite_points",
         what + ": dropped " + std::to_string(bad) + " non-finite points");
  }
  if (out.empty()) {
    Warn("empty_scans", what + " has no finite points; skipped");
    return std::nullopt;
  }
  return out;
}

void AnchoredMapper::Warn(const std::string& kind, const std::string& message) {
  counts_.Add(kind);
  if (warned_[kind]) {
    logger_->Debug(message);
    return;
  }
  warned_[kind] = true;
  logger_->Warn(message + " (further ones counted in diagnostics.json: mappers." + name() + "." +
                kind + ")");
}

void AnchoredMapper::CountPosesWithoutData(const std::set<std::int64_t>& with_data) {
  std::size_t n = 0;
  for (const auto& [id, pose] : poses_) n += with_data.count(id) == 0;
  counts_.Set("poses_without_data", static_cast<double>(n));
  // Keyframes without a scan (IMU-forced, or a revision of a keyframe this mapper never got
  // data for) are normal: said once, not warned.
  if (n > 0)
    logger_->Info(name() + ": " + std::to_string(n) +
                  " keyframe poses without data for this mapper (ignored)");
}

void AnchoredMapper::WarnUnplaced(std::size_t unplaced) {
  counts_.Set("unplaced_keyframes", static_cast<double>(unplaced));
  if (unplaced == 0) return;
  logger_->Warn(name() + ": " + std::to_string(unplaced) +
                " keyframes with data never got a pose on the PoseBus; their data is not in "
                "the layers");
}

}  // namespace fieldslam::mappers
