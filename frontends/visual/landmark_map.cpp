#include "frontends/visual/landmark_map.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace fieldslam::frontends::visual {

Eigen::Matrix3d TriangulationCovariance(const RectifiedCamera& camera,
                                        const Eigen::Vector3d& p_camera, double disparity,
                                        double sigma_px) {
  const double z = p_camera.z();
  Eigen::Matrix3d J;
  J << z / camera.fx, 0.0, -p_camera.x() / disparity,  //
      0.0, z / camera.fy, -p_camera.y() / disparity,   //
      0.0, 0.0, -z / disparity;
  return sigma_px * sigma_px * J * J.transpose();
}

std::int64_t LandmarkMap::Add(Landmark landmark) {
  landmark.id = next_id_++;
  landmarks_.push_back(landmark);
  return landmark.id;
}

bool LandmarkMap::Fuse(std::size_t index, const Eigen::Vector3d& p_world,
                       const Eigen::Matrix3d& covariance) {
  Landmark& l = landmarks_[index];
  const Eigen::Vector3d diff = p_world - l.p_world;
  const Eigen::Matrix3d sum = l.covariance + covariance;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(sum);
  if (ldlt.info() != Eigen::Success) return false;
  if (diff.dot(ldlt.solve(diff)) > 11.34) return false;
  // Information-weighted mean: P = (P1^-1 + P2^-1)^-1 = P1 (P1 + P2)^-1 P2.
  const Eigen::Matrix3d gain = l.covariance * ldlt.solve(Eigen::Matrix3d::Identity());
  l.p_world += gain * diff;
  l.covariance = gain * covariance;
  l.covariance = 0.5 * (l.covariance + l.covariance.transpose()).eval();
  return true;
}

void LandmarkMap::Cull(std::int64_t frame) {
  auto bad = [&](const Landmark& l) {
    if (l.created_frame == frame) return false;
    if (frame - l.last_seen_frame > options_.max_unseen_frames) return true;
    return l.visible_count >= 4 &&
           l.found_count < options_.min_found_ratio * static_cast<double>(l.visible_count);
  };
  landmarks_.erase(std::remove_if(landmarks_.begin(), landmarks_.end(), bad), landmarks_.end());
  const std::size_t limit = static_cast<std::size_t>(options_.max_landmarks);
  if (landmarks_.size() > limit) {
    // Oldest last seen first; the vector is in creation order, so stable_partition keeps it.
    std::vector<std::int64_t> seen;
    seen.reserve(landmarks_.size());
    for (const auto& l : landmarks_) seen.push_back(l.last_seen_frame);
    std::nth_element(seen.begin(), seen.begin() + static_cast<std::ptrdiff_t>(seen.size() - limit),
                     seen.end());
    const std::int64_t cut = seen[seen.size() - limit];
    std::size_t to_remove = landmarks_.size() - limit;
    landmarks_.erase(std::remove_if(landmarks_.begin(), landmarks_.end(),
                                    [&](const Landmark& l) {
                                      if (to_remove > 0 && l.last_seen_frame < cut) {
                                        --to_remove;
                                        return true;
                                      }
                                      return false;
                                    }),
                     landmarks_.end());
  }
}

ProjectionSearch SearchByProjection(const LandmarkMap& map, const core::SE3& T_camera_world,
                                    const RectifiedCamera& camera, const ImageFeatures& features,
                                    const OrbExtractor& extractor, double radius_px,
                                    const TrackingOptions& options) {
  ProjectionSearch out;
  const auto& landmarks = map.landmarks();
  const Eigen::Matrix3d R = T_camera_world.rotation.toRotationMatrix();
  const Eigen::Vector3d& t = T_camera_world.translation;
  std::vector<int> owner_distance(features.size(), 257);
  std::vector<int> owner(features.size(), -1);
  std::vector<int> candidates;
  for (int li = 0; li < static_cast<int>(landmarks.size()); ++li) {
    const Landmark& l = landmarks[static_cast<std::size_t>(li)];
    const Eigen::Vector3d p = R * l.p_world + t;
    if (p.z() <= 0.1) continue;
    const double u = camera.fx * p.x() / p.z() + camera.cx;
    const double v = camera.fy * p.y() / p.z() + camera.cy;
    if (u < 0.0 || v < 0.0 || u > camera.width - 1.0 || v > camera.height - 1.0) continue;
    out.visible.push_back(li);
    features.Near(u, v, radius_px * extractor.LevelScale(l.octave), &candidates);
    int best = 257, second = 257, best_f = -1;
    for (int f : candidates) {
      if (std::abs(features.keypoints[static_cast<std::size_t>(f)].octave - l.octave) > 1) {
        continue;
      }
      const int h = Hamming(l.descriptor, features.descriptors[static_cast<std::size_t>(f)]);
      if (h < best) {
        second = best;
        best = h;
        best_f = f;
      } else if (h < second) {
        second = h;
      }
    }
    if (best_f < 0 || best > options.max_hamming) continue;
    if (second <= 256 && static_cast<double>(best) >= options.ratio * second) continue;
    if (best >= owner_distance[static_cast<std::size_t>(best_f)]) continue;
    owner_distance[static_cast<std::size_t>(best_f)] = best;
    owner[static_cast<std::size_t>(best_f)] = li;
  }
  for (int f = 0; f < static_cast<int>(features.size()); ++f) {
    if (owner[static_cast<std::size_t>(f)] >= 0) {
      out.matches.push_back(
          {owner[static_cast<std::size_t>(f)], f, owner_distance[static_cast<std::size_t>(f)]});
    }
  }
  return out;
}

}  // namespace fieldslam::frontends::visual
