#include "eval/kitti_drift.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "core/error.hpp"

namespace fieldslam::eval {

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix4d To4x4(const io::Pose34& p) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topRows<3>() = p;
  return m;
}

KittiDrift Compute(const std::vector<io::Pose34>& gt, const std::vector<io::Pose34>& result,
                   const std::vector<char>& present, const KittiDriftOptions& options) {
  if (options.step_frames == 0) core::ThrowInvalidArgument("KITTI drift: step must be >= 1");
  if (options.lengths_m.empty()) core::ThrowInvalidArgument("KITTI drift: no segment lengths");
  for (double l : options.lengths_m) {
    if (!(l > 0.0)) core::ThrowInvalidArgument("KITTI drift: segment lengths must be > 0");
  }
  if (gt.size() < 2) core::ThrowInvalidArgument("KITTI drift needs at least 2 frames");
  KittiDrift out;
  std::vector<double> dist(gt.size(), 0.0);
  for (std::size_t i = 1; i < gt.size(); ++i) {
    const Eigen::Vector3d d = gt[i - 1].col(3) - gt[i].col(3);
    dist[i] = dist[i - 1] + std::sqrt(d.x() * d.x() + d.y() * d.y() + d.z() * d.z());
  }
  out.gt_length_m = dist.empty() ? 0.0 : dist.back();
  struct Sums {
    double t = 0.0;
    double r = 0.0;
    std::size_t n = 0;
  };
  std::vector<Sums> sums(options.lengths_m.size());
  double t_total = 0.0;
  double r_total = 0.0;
  for (std::size_t first = 0; first < gt.size(); first += options.step_frames) {
    for (std::size_t li = 0; li < options.lengths_m.size(); ++li) {
      const double len = options.lengths_m[li];
      // First frame whose distance exceeds dist[first] + len (dist is non-decreasing).
      const auto it = std::upper_bound(dist.begin() + static_cast<std::ptrdiff_t>(first),
                                       dist.end(), dist[first] + len);
      if (it == dist.end()) continue;
      const std::size_t last = static_cast<std::size_t>(it - dist.begin());
      if (!present[first] || !present[last]) continue;
      const Eigen::Matrix4d delta_gt = To4x4(gt[first]).inverse() * To4x4(gt[last]);
      const Eigen::Matrix4d delta_res = To4x4(result[first]).inverse() * To4x4(result[last]);
      const Eigen::Matrix4d e = delta_res.inverse() * delta_gt;
      const double d = 0.5 * (e(0, 0) + e(1, 1) + e(2, 2) - 1.0);
      const double r_err = std::acos(std::max(std::min(d, 1.0), -1.0));
      const double t_err = std::sqrt(e(0, 3) * e(0, 3) + e(1, 3) * e(1, 3) + e(2, 3) * e(2, 3));
      if (!std::isfinite(r_err) || !std::isfinite(t_err)) {
        core::ThrowNumerical("KITTI drift: a segment error is not finite (singular pose?)");
      }
      KittiSegment s;
      s.first_frame = first;
      s.last_frame = last;
      s.length_m = len;
      s.t_err = t_err / len;
      s.r_err = r_err / len;
      s.speed_mps = len / (0.1 * static_cast<double>(last - first + 1));
      out.segment_errors.push_back(s);
      sums[li].t += s.t_err;
      sums[li].r += s.r_err;
      ++sums[li].n;
      t_total += s.t_err;
      r_total += s.r_err;
    }
  }
  out.segments = out.segment_errors.size();
  if (out.segments == 0) {
    throw core::Error(core::ErrorKind::kInput, {},
                      "KITTI drift: no segment of the requested lengths fits in the " +
                          std::to_string(gt.size()) + "-frame ground truth (path length " +
                          std::to_string(out.gt_length_m) + " m)");
  }
  const double n = static_cast<double>(out.segments);
  out.t_drift_percent = t_total / n * 100.0;
  out.r_drift_deg_per_100m = r_total / n / kPi * 180.0 * 100.0;
  for (std::size_t li = 0; li < options.lengths_m.size(); ++li) {
    KittiLengthDrift l;
    l.length_m = options.lengths_m[li];
    l.segments = sums[li].n;
    if (sums[li].n > 0) {
      const double c = static_cast<double>(sums[li].n);
      l.t_drift_percent = sums[li].t / c * 100.0;
      l.r_drift_deg_per_100m = sums[li].r / c / kPi * 180.0 * 100.0;
    }
    out.per_length.push_back(l);
  }
  return out;
}

}  // namespace

KittiDrift ComputeKittiDrift(const std::vector<io::Pose34>& gt,
                             const std::vector<io::Pose34>& result,
                             const KittiDriftOptions& options) {
  if (gt.size() != result.size()) {
    throw core::Error(core::ErrorKind::kInput, {},
                      "KITTI drift needs one result pose per ground-truth frame: " +
                          std::to_string(gt.size()) + " vs " + std::to_string(result.size()));
  }
  return Compute(gt, result, std::vector<char>(gt.size(), 1), options);
}

KittiDrift ComputeKittiDrift(const io::TrajectoryTable& gt, const io::TrajectoryTable& result,
                             const KittiDriftOptions& options) {
  if (result.frame_ids.empty()) {
    if (gt.size() != result.size()) {
      core::ThrowInput(result.source, std::nullopt,
                       "has " + std::to_string(result.size()) + " poses but the ground truth " +
                           gt.source + " has " + std::to_string(gt.size()) +
                           " (write frame indices in a 13th leading column to skip frames)");
    }
    return ComputeKittiDrift(gt.poses, result.poses, options);
  }
  std::vector<io::Pose34> r(gt.size(), io::Pose34::Zero());
  std::vector<char> present(gt.size(), 0);
  for (std::size_t i = 0; i < result.size(); ++i) {
    const auto f = result.frame_ids[i];
    if (f < 0 || static_cast<std::size_t>(f) >= gt.size()) {
      core::ThrowInput(
          result.source,
          result.lines.empty() ? std::nullopt : std::optional<std::int64_t>(result.lines[i]),
          "frame index " + std::to_string(f) + " outside the ground truth's " +
              std::to_string(gt.size()) + " frames");
    }
    r[static_cast<std::size_t>(f)] = result.poses[i];
    present[static_cast<std::size_t>(f)] = 1;
  }
  return Compute(gt.poses, r, present, options);
}

}  // namespace fieldslam::eval
