#pragma once
/// The KITTI odometry metric: translational drift (%) and rotational drift (deg/100 m) over
/// segments of 100, 200, ..., 800 m, as the KITTI devkit's evaluate_odometry.cpp computes it
/// (Geiger et al., CVPR 2012; also Huangying-Zhan/kitti-odom-eval kitti_odometry.py):
///   dist_k = accumulated ground-truth path length at frame k;
///   for every first frame f = 0, 10, 20, ... and length L: last = the first frame l >= f with
///     dist_l > dist_f + L (skip when none);
///   E = (P_f^-1 P_l)^-1 (Q_f^-1 Q_l) with full matrix inverses (Q ground truth, P result);
///   t_err = |t(E)| / L, r_err = acos(clamp((tr R(E) - 1) / 2, -1, 1)) / L;
///   drift = mean over all segments (all lengths pooled): t% = 100 mean(t_err),
///   r = mean(r_err) * 180/pi * 100 (deg/100 m); per length the same means over its segments.
/// Results with a frame index (13-column files) may skip frames: segments whose first or last
/// frame has no result are skipped (kitti-odom-eval's extension). Distances always come from
/// the ground truth as given (the devkit's definition; kitti-odom-eval re-bases only the frames
/// present in the result, which changes the distances when the result skips leading frames).

#include <cstddef>
#include <vector>

#include "io/trajectory_io.hpp"

namespace fieldslam::eval {

/// One evaluated segment.
struct KittiSegment {
  std::size_t first_frame = 0;  ///< Start frame.
  std::size_t last_frame = 0;   ///< End frame.
  double length_m = 0.0;        ///< Segment length L, m.
  double t_err = 0.0;           ///< Translation error per length, m/m.
  double r_err = 0.0;           ///< Rotation error per length, rad/m.
  double speed_mps = 0.0;       ///< L / (0.1 s * frames), the devkit's speed at 10 Hz.
};

/// Drift at one segment length.
struct KittiLengthDrift {
  double length_m = 0.0;              ///< L, m.
  std::size_t segments = 0;           ///< Segments evaluated.
  double t_drift_percent = 0.0;       ///< 100 * mean t_err.
  double r_drift_deg_per_100m = 0.0;  ///< mean r_err in deg/100 m.
};

/// The KITTI odometry drift of a result against ground truth.
struct KittiDrift {
  double t_drift_percent = 0.0;              ///< Translational drift, %.
  double r_drift_deg_per_100m = 0.0;         ///< Rotational drift, deg/100 m.
  std::size_t segments = 0;                  ///< Segments evaluated (all lengths).
  std::vector<KittiLengthDrift> per_length;  ///< Per segment length.
  std::vector<KittiSegment> segment_errors;  ///< Every segment (the devkit's errors file).
  double gt_length_m = 0.0;                  ///< Path length of the ground truth, m.
};

/// Options of the drift metric (defaults are the devkit's).
struct KittiDriftOptions {
  std::vector<double> lengths_m = {100, 200, 300, 400, 500, 600, 700, 800};  ///< L values, m.
  std::size_t step_frames = 10;  ///< A segment starts every this many frames.
};

/// Drift of `result` against `gt` (frame i of gt is pose i; result frames from frame_ids when
/// present, else 0..n-1). Throws kInput when frames do not line up or no segment fits (a
/// trajectory shorter than the shortest length), kInvalidArgument for bad options.
KittiDrift ComputeKittiDrift(const io::TrajectoryTable& gt, const io::TrajectoryTable& result,
                             const KittiDriftOptions& options = {});

/// The same on plain pose lists (result[i] pairs with gt[i]).
KittiDrift ComputeKittiDrift(const std::vector<io::Pose34>& gt,
                             const std::vector<io::Pose34>& result,
                             const KittiDriftOptions& options = {});

}  // namespace fieldslam::eval
