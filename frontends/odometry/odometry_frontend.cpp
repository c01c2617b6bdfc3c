#include "frontends/odometry/odometry_frontend.hpp"

#include <cmath>

#include "core/units.hpp"

namespace fieldslam::frontends::odometry {

void OdometryFrontend::Consume(const core::Measurement& m, EstimatorContext& ctx) {
  const auto* pose = std::get_if<core::OdometryPose>(&m);
  if (pose == nullptr) return;
  const double norm = pose->q_odom_body.norm();
  if (!pose->t_odom_body.allFinite() || !pose->q_odom_body.allFinite() ||
      std::abs(norm - 1.0) > 1e-3) {
    counts_.Add("rejected");
    ctx.log().Warn("odometry: pose " + std::to_string(pose->index) +
                   " skipped: non-finite values or a rotation that is not a unit quaternion");
    return;
  }
  if (!poses_.empty() && pose->stamp_ns <= poses_.rbegin()->first) {
    counts_.Add("rejected");
    ctx.log().Warn("odometry: pose " + std::to_string(pose->index) +
                   " skipped: stamp not after the previous pose");
    return;
  }
  const core::SE3 T(Eigen::Quaterniond(pose->q_odom_body / norm), pose->t_odom_body);
  poses_[pose->stamp_ns] = T;
  counts_.Add("poses");
  ctx.ReportFramePose(pose->stamp_ns, T);
  ctx.ProposeKeyframe(pose->stamp_ns);
}

std::optional<core::SE3> OdometryFrontend::PoseAt(core::Timestamp stamp) const {
  if (poses_.empty()) return std::nullopt;
  auto hi = poses_.lower_bound(stamp);
  if (hi != poses_.end() && hi->first == stamp) return hi->second;
  if (hi == poses_.begin() || hi == poses_.end()) return std::nullopt;
  auto lo = std::prev(hi);
  const double s =
      static_cast<double>(stamp - lo->first) / static_cast<double>(hi->first - lo->first);
  return core::Interpolate(lo->second, hi->second, s);
}

void OdometryFrontend::OnKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                                  EstimatorContext& ctx) {
  if (!previous) return;
  const auto a = PoseAt(*previous);
  const auto b = PoseAt(stamp);
  if (!a || !b) {
    ctx.log().Warn("odometry: no poses around keyframe t=" +
                   std::to_string(static_cast<double>(stamp) * 1e-9) + " s; no constraint");
    return;
  }
  core::RelativePoseConstraint c;
  c.from_ns = *previous;
  c.to_ns = stamp;
  c.T_from_to = a->Inverse() * *b;
  c.source = "odometry";
  const double d = c.T_from_to.translation.norm();
  constexpr double kDeg = core::DegToRad(1.0);
  const double st =
      std::max(options_.translation_sigma_min_m, options_.translation_sigma_fraction * d);
  const double sr =
      kDeg * std::max(options_.rotation_sigma_min_deg, options_.rotation_sigma_deg_per_m * d);
  c.information.setZero();
  c.information.diagonal() << Eigen::Vector3d::Constant(1.0 / (st * st)),
      Eigen::Vector3d::Constant(1.0 / (sr * sr));
  ctx.Add(c);
  poses_.erase(poses_.begin(), poses_.lower_bound(*previous));
}

}  // namespace fieldslam::frontends::odometry
