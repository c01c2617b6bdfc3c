#include "frontends/lidar/loop_closure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <iterator>
#include <sstream>

#include "core/units.hpp"
#include "frontends/lidar/scan_pair_registration.hpp"
#include "frontends/lidar/voxel_downsample.hpp"

namespace fieldslam::frontends::lidar {

namespace {

bool Finite(const core::SE3& T) {
  return T.translation.allFinite() && T.rotation.coeffs().allFinite();
}

// The rotation that removes the body's roll and pitch and keeps its heading: R_level_body with
// R_world_body = Rz(yaw) R_level_body (Scan Context wants z up).
Eigen::Quaterniond Levelling(const Eigen::Quaterniond& q_world_body) {
  const Eigen::Matrix3d R = q_world_body.normalized().toRotationMatrix();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return (Eigen::Quaterniond(Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ())) *
          q_world_body.normalized())
      .normalized();
}

}  // namespace

LoopCloser::LoopCloser(const LoopClosureOptions& options, double point_sigma_m)
    : options_(options),
      point_sigma_m_(point_sigma_m),
      places_(options.place_recognition.scan_context) {}

void LoopCloser::AddKeyframe(core::Timestamp stamp, const std::vector<Eigen::Vector3d>& points_body,
                             const std::optional<core::SE3>& T_world_body) {
  const std::vector<Eigen::Vector3d> kept = VoxelDownsample(points_body, options_.store_voxel_m);
  const bool newest = place_index_.empty() || stamp > place_index_.rbegin()->first;
  if (options_.enabled && options_.place_recognition.enabled && T_world_body &&
      Finite(*T_world_body) && newest) {
    const Eigen::Quaterniond level = Levelling(T_world_body->rotation);
    std::vector<Eigen::Vector3f> levelled;
    levelled.reserve(kept.size());
    for (const auto& p : kept) levelled.push_back((level * p).cast<float>());
    places_.Add(stamp, stamp,
                loop::MakeScanContext(levelled, options_.place_recognition.scan_context));
    place_index_[stamp] = {places_.size() - 1, level};
  }
  std::vector<Eigen::Vector3f>& out = keyframes_[stamp];
  stored_points_ -= out.size();
  out.clear();
  out.reserve(kept.size());
  for (const auto& p : kept) out.push_back(p.cast<float>());
  stored_points_ += out.size();
  const std::size_t cap = static_cast<std::size_t>(std::max(0, options_.max_stored_points));
  while (stored_points_ > cap && keyframes_.size() > 1) {
    stored_points_ -= keyframes_.begin()->second.size();
    keyframes_.erase(keyframes_.begin());
    ++forgotten_;
  }
}

std::optional<std::pair<core::Timestamp, core::SE3>> LoopCloser::Nearest(
    const Eigen::Vector3d& p_world, core::Timestamp newest, const PoseOf& pose_of) const {
  return loop::NearestWithin(keyframes_, newest, p_world, options_.search_radius_m, pose_of);
}

std::vector<Eigen::Vector3d> LoopCloser::Submap(core::Timestamp centre_stamp,
                                                const core::SE3& T_centre_world,
                                                core::Timestamp newest,
                                                const PoseOf& pose_of) const {
  const auto centre = keyframes_.find(centre_stamp);
  auto first = centre, last = std::next(centre);
  for (int i = 0; i < options_.submap_keyframes && first != keyframes_.begin(); ++i) --first;
  for (int i = 0;
       i < options_.submap_keyframes && last != keyframes_.end() && last->first <= newest; ++i)
    ++last;
  std::vector<Eigen::Vector3d> submap;
  for (auto it = first; it != last; ++it) {
    const std::optional<core::SE3> T = pose_of(it->first);
    if (!T || !Finite(*T)) continue;
    const core::SE3 T_centre_k = T_centre_world * *T;
    for (const auto& p : it->second) submap.push_back(T_centre_k * p.cast<double>());
  }
  // The keyframes overlap: one point per store voxel of their union.
  return VoxelDownsample(submap, options_.store_voxel_m);
}

std::optional<std::pair<core::Timestamp, core::SE3>> LoopCloser::Place(
    core::Timestamp stamp, core::Timestamp newest, const PoseOf& pose_of) const {
  const auto self = place_index_.find(stamp);
  if (self == place_index_.end()) return std::nullopt;
  const loop::PlaceQuery q = places_.Query(places_.descriptor(self->second.first), stamp);
  if (!q.match || q.match->stamp_ns > newest || !keyframes_.count(q.match->stamp_ns))
    return std::nullopt;
  const auto candidate = place_index_.find(q.match->stamp_ns);
  const std::optional<core::SE3> T_world_candidate = pose_of(q.match->stamp_ns);
  const std::optional<core::SE3> T_world_new = pose_of(stamp);
  if (candidate == place_index_.end() || !T_world_candidate || !T_world_new) return std::nullopt;
  // Farther apart than the drift the path between them allows: a look-alike place.
  if (max_drift_m_ &&
      (T_world_candidate->translation - T_world_new->translation).norm() >
          max_drift_m_(q.match->stamp_ns, stamp) + options_.place_recognition.max_correction_m)
    return std::nullopt;
  // In the levelled frames p_candidate = Rz(yaw) p_new (the descriptor's shift), at an unknown
  // offset the registration finds: T_from_to = R_level_from^-1 Rz(yaw) R_level_to.
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(q.match->yaw_rad, Eigen::Vector3d::UnitZ()));
  const core::SE3 guess(
      (candidate->second.second.conjugate() * yaw * self->second.second).normalized(),
      Eigen::Vector3d::Zero());
  return std::make_pair(q.match->stamp_ns, guess);
}

std::vector<core::Timestamp> LoopCloser::Stamps() const {
  std::vector<core::Timestamp> out;
  out.reserve(keyframes_.size());
  for (const auto& [stamp, points] : keyframes_) out.push_back(stamp);
  return out;
}

LoopAttempt LoopCloser::Detect(core::Timestamp stamp, const PoseOf& pose_of) {
  const std::optional<LoopJob> job = Prepare(stamp, pose_of);
  return job ? Solve(*job) : LoopAttempt();
}

std::optional<LoopJob> LoopCloser::Prepare(core::Timestamp stamp, const PoseOf& pose_of) {
  const auto self = keyframes_.find(stamp);
  if (!options_.enabled || self == keyframes_.end() || self->second.empty()) return std::nullopt;
  if (options_.voxel_sizes_m.empty()) return std::nullopt;
  // In seconds: a huge min_interval_s or min_age_s does not overflow the stamps.
  if (last_attempt_ && core::ToSeconds(stamp - *last_attempt_) < options_.min_interval_s)
    return std::nullopt;
  const std::optional<core::SE3> T_world_new = pose_of(stamp);
  if (!T_world_new || !Finite(*T_world_new)) return std::nullopt;
  if (!(core::ToSeconds(stamp - keyframes_.begin()->first) >= options_.min_age_s))
    return std::nullopt;  // nothing old enough (also keeps the stamp arithmetic below in range)
  // Strictly older than the new keyframe, also with min_age_s 0 (no closure with itself).
  const core::Timestamp newest_candidate =
      std::min(stamp - 1, stamp - core::FromSeconds(options_.min_age_s));
  const std::optional<std::pair<core::Timestamp, core::SE3>> best =
      Nearest(T_world_new->translation, newest_candidate, pose_of);
  LoopJob job;
  job.to_ns = stamp;
  if (best) {
    job.from_ns = best->first;
    const core::SE3 T_best_world = best->second.Inverse();
    job.submap = Submap(best->first, T_best_world, newest_candidate, pose_of);
    job.guess = T_best_world * *T_world_new;
    job.max_correction_m = options_.max_correction_m;
    job.max_rotation_deg = options_.max_rotation_deg;
  } else {
    // Nothing within the search radius: the drift may have outgrown it.
    const auto place =
        options_.place_recognition.enabled ? Place(stamp, newest_candidate, pose_of) : std::nullopt;
    if (!place) return std::nullopt;
    job.from_ns = place->first;
    job.submap = Submap(place->first, pose_of(place->first)->Inverse(), newest_candidate, pose_of);
    job.guess = place->second;
    job.place_recognition = true;
    job.max_correction_m = options_.place_recognition.max_correction_m;
    job.max_rotation_deg = options_.place_recognition.max_rotation_deg;
  }
  if (!job.place_recognition) last_attempt_ = stamp;
  job.source.reserve(self->second.size());
  for (const auto& p : self->second) job.source.push_back(p.cast<double>());
  return job;
}

LoopAttempt LoopCloser::TrySolve(const LoopJob& job) const {
  try {
    return Solve(job);
  } catch (const std::exception& e) {
    LoopAttempt a;
    a.tried = true;
    a.constraint.from_ns = job.from_ns;
    a.constraint.to_ns = job.to_ns;
    a.failed = true;
    a.reason = std::string("failed: ") + e.what();
    return a;
  }
}

LoopAttempt LoopCloser::Solve(const LoopJob& job) const {
  LoopAttempt attempt;
  attempt.place_recognition = job.place_recognition;
  ScanPairOptions pair;
  pair.voxel_sizes_m = options_.voxel_sizes_m;
  pair.registration.remap_fraction = options_.weak_mode_fraction;
  pair.registration.max_iterations = options_.max_iterations;
  pair.registration.convergence_threshold = 1e-3;
  const core::SE3& guess = job.guess;
  const std::vector<Eigen::Vector3d>& source = job.source;
  const RegistrationResult r = RegisterScanPair(source, job.submap, guess, pair);
  attempt.tried = true;
  const core::SE3 moved = guess.Inverse() * r.T_target_source;
  attempt.correction_m = moved.translation.norm();
  const double rotation_deg = core::RadToDeg(core::AngleOf(moved.rotation));
  VoxelHashMap fine(options_.voxel_sizes_m.back(), 20);
  fine.AddPoints(job.submap);
  attempt.inlier_ratio =
      EvaluateFit(source, fine, r.T_target_source, options_.fit_radius_m).inlier_ratio;

  core::RelativePoseConstraint& c = attempt.constraint;
  c.from_ns = job.from_ns;
  c.to_ns = job.to_ns;
  c.T_from_to = r.T_target_source;
  c.source = "lidar_loop";
  c.loop_closure = true;
  // The Hessian's rho is in the new keyframe's frame; the factor's translation residual is in
  // the earlier one's, its rotation on the right of the new one: B = diag(R_ab, I).
  core::Matrix6d B = core::Matrix6d::Identity();
  B.topLeftCorner<3, 3>() = c.T_from_to.rotation.toRotationMatrix();
  // Only the modes ICP solved (no floor along the held ones: the odometry carries that).
  std::array<bool, 6> keep{};
  bool any = false;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    keep[i] = r.degeneracy.modes.eigenvalues(static_cast<int>(i)) >= options_.weak_mode_fraction;
    any = any || keep[i];
  }
  const core::Matrix6d H = ProjectOntoModes(r.hessian, r.degeneracy.modes, keep, 0.0, 0.0);
  c.information =
      B * H * B.transpose() / (point_sigma_m_ * point_sigma_m_ * options_.information_inflation);

  std::ostringstream why;
  if (!r.T_target_source.translation.allFinite() || !c.information.allFinite()) {
    why << "not finite";
  } else if (!any) {
    why << "no well-constrained direction";
  } else if (attempt.inlier_ratio < options_.min_inlier_ratio) {
    why << "poor fit (" << attempt.inlier_ratio << " of the points within " << options_.fit_radius_m
        << " m)";
  } else if (attempt.correction_m > job.max_correction_m || rotation_deg > job.max_rotation_deg) {
    why << "moved the guess " << attempt.correction_m << " m, " << rotation_deg << " deg";
  }
  attempt.reason = why.str();
  attempt.accepted = attempt.reason.empty();
  return attempt;
}

}  // namespace fieldslam::frontends::lidar
