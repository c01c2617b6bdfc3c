#pragma once
/// LiDAR loop closure: when the estimate comes back to a place its keyframes passed earlier
/// (the next lap under a canopy, the return leg of a flight along a canal, the next row of a
/// field), the new keyframe's scan is registered against a submap of the earlier keyframes
/// there, placed with their current estimates, and the result is handed to the graph as a
/// relative pose from the earlier keyframe (LidarFrontend, `lidar_frontend.loop_closure`).
///
/// Per keyframe (at most one attempt per `min_interval_s`): the candidate is the stored
/// keyframe nearest in position to the new one's estimate among those at least `min_age_s`
/// older, within `search_radius_m`; the submap is that keyframe and its `submap_keyframes`
/// neighbours on each side (in time), in the candidate's body frame, one point per
/// `store_voxel_m`. The registration is coarse to fine (RegisterScanPair, `voxel_sizes_m`)
/// from the estimates' relative pose, with the odometry's solution remapping: modes below
/// `weak_mode_fraction` keep the guess. It is accepted when at least `min_inlier_ratio` of the
/// points lie within `fit_radius_m` of the submap and the registration moved the guess by at
/// most `max_correction_m` / `max_rotation_deg`. The information is the finest stage's
/// point-to-plane Hessian divided by point_sigma^2 (lidar_frontend.point_sigma_m) and
/// `information_inflation`, kept only along the modes ICP solved (no floor along the others:
/// the odometry carries one). So along a canal axis a closure hands out nothing: measured on
/// the simulated canal, registering the return leg against the outbound keyframes placed the
/// axis 1.0 m RMS off the truth where the estimate's guess was 0.19 m off (docs/LIDAR.md).
///
/// The search trusts the estimate: a closure is only looked for within `search_radius_m` of
/// it, and the inlier test cannot tell places apart where the scene repeats along an axis (the
/// canal's banks fit anywhere along it), which the weak-mode projection then covers: without
/// GNSS the canal's online estimate drifts metres along the axis, so closures pair keyframes
/// metres apart along it and hand out only the directions across it.
///
/// Threads: Prepare (the search and the submap, which read the estimates) runs on the caller's
/// thread; Solve (the registration and the decision) reads only its LoopJob and the options,
/// so it may run on a worker while AddKeyframe goes on (LidarFrontend's background mode).
///
/// Frames: points and poses are the estimator's body frame (the frontend converts the scan
/// from the LiDAR frame); poses come from EstimatorContext::PredictState, i.e. the keyframes'
/// current estimates (optimized ones once they were in a solve).

#include <Eigen/Core>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/config.hpp"
#include "core/graph_constraints.hpp"
#include "core/se3.hpp"
#include "core/time.hpp"
#include "frontends/lidar/registration.hpp"
#include "frontends/loop/loop_guard.hpp"
#include "frontends/loop/proximity.hpp"
#include "frontends/loop/scan_context.hpp"

namespace fieldslam::frontends::lidar {

/// Place recognition (YAML `lidar_frontend.loop_closure.place_recognition:`): when no stored
/// keyframe lies within search_radius_m of the estimate (the drift outgrew it), the candidate
/// is the keyframe whose Scan Context (frontends/loop/scan_context.hpp) matches, the guess its
/// yaw at zero translation; the closure is registered as any other, with its own correction
/// limits, and goes to the graph only through the pairwise-consistency guard
/// (frontends/loop/loop_guard.hpp). A match whose estimate lies farther from the new keyframe's
/// than the guard's drift bound for the path between them (a look-alike stretch of a canal) is
/// not registered at all. Its attempts have a rate limit of their own (min_interval_s), so the
/// proximity search's schedule does not depend on them.
struct PlaceRecognitionOptions {
  bool enabled = true;                    ///< Look for places beyond the search radius.
  loop::ScanContextOptions scan_context;  ///< The descriptor and its database.
  double max_correction_m = 8.0;          ///< Registration may move the guess this far, m.
  double max_rotation_deg = 10.0;         ///< And rotate it this much, deg.
  loop::LoopGuardOptions guard;           ///< Pairwise consistency before the graph.

  void Visit(core::ConfigVisitor& v) {
    v.Field("enabled", enabled,
            core::Spec("",
                       "when no stored keyframe lies within search_radius_m of the estimate, "
                       "look for the place by its Scan Context descriptor"));
    v.Section("scan_context", scan_context, "the rotation-invariant place descriptor");
    v.Field("max_correction_m", max_correction_m,
            core::Spec("m", "a place-recognition closure may move the descriptor's guess this far")
                .Min(0.0));
    v.Field("max_rotation_deg", max_rotation_deg,
            core::Spec("deg", "and rotate it this much").Min(0.0));
    v.Section("guard", guard,
              "place-recognition closures reach the graph only when pairwise consistent");
  }
};

/// Options of LoopCloser (YAML `lidar_frontend.loop_closure:`).
struct LoopClosureOptions {
  bool enabled = false;              ///< Look for loop closures at all.
  double min_age_s = 10.0;           ///< Candidates are at least this much older, s.
  double search_radius_m = 10.0;     ///< Candidate within this of the new keyframe's estimate, m.
  double min_interval_s = 1.0;       ///< At most one attempt per this time, s.
  int submap_keyframes = 20;         ///< Keyframes on each side of the candidate in the submap.
  double store_voxel_m = 0.3;        ///< Keyframe scans are stored at this voxel size, m.
  int max_stored_points = 20000000;  ///< Beyond, the oldest keyframes are forgotten (12 B each).
  std::vector<double> voxel_sizes_m = {4.0, 2.0, 1.0, 0.5};  ///< Registration stages, m.
  int max_iterations = 30;                                   ///< ICP steps per stage at most.
  double weak_mode_fraction = 0.02;  ///< Modes below this fraction are held and not handed out.
  double fit_radius_m = 0.3;         ///< Inlier radius of the acceptance test, m.
  double min_inlier_ratio = 0.5;     ///< Accepted when at least this fraction fits, 1.
  double max_correction_m = 3.0;     ///< Rejected when the registration moved the guess farther, m.
  double max_rotation_deg = 3.0;     ///< Rejected when it rotated the guess more, deg.
  double information_inflation = 100.0;  ///< Divides the information (correlated residuals).
  bool background = true;                ///< Register as a TBB task beside the scans.
  int batch_passes = 1;  ///< Searches again after the final batch, from its estimates (0: off).
  int deliver_after_keyframes = 3;  ///< A background result goes out this many keyframes later.
                                    ///< (estimator keyframes; below backend.window_size)
  PlaceRecognitionOptions place_recognition;  ///< Candidates beyond the search radius.

  void Visit(core::ConfigVisitor& v) {
    v.Field("enabled", enabled,
            core::Spec("",
                       "register keyframes against the earlier keyframes of the same place "
                       "(the return leg of a flight) and hand the result to the graph"));
    v.Field("min_age_s", min_age_s,
            core::Spec("s", "loop candidates are keyframes at least this much older").Min(0.0));
    v.Field("search_radius_m", search_radius_m,
            core::Spec("m",
                       "a candidate lies within this distance of the new keyframe's estimate "
                       "(0: none; place recognition alone)")
                .Min(0.0));
    v.Field("min_interval_s", min_interval_s,
            core::Spec("s", "at most one loop-closure attempt per this time").Min(0.0));
    v.Field("submap_keyframes", submap_keyframes,
            core::Spec("", "keyframes on each side of the candidate that make up its submap")
                .Range(0, 1000));
    v.Field("store_voxel_m", store_voxel_m,
            core::Spec("m", "voxel size of the keyframe scans kept for loop closure").Min(0.05));
    v.Field("max_stored_points", max_stored_points,
            core::Spec("",
                       "points kept for loop closure at most (12 bytes each); beyond, the "
                       "oldest keyframes are forgotten")
                .Min(1000));
    v.Field("voxel_sizes_m", voxel_sizes_m,
            core::Spec("m", "voxel sizes of the coarse-to-fine registration stages, coarse first")
                .Min(0.05));
    v.Field("max_iterations", max_iterations,
            core::Spec("", "Gauss-Newton steps per registration stage at most").Range(1, 1000));
    v.Field("weak_mode_fraction", weak_mode_fraction,
            core::Spec("",
                       "normalized 6x6 Hessian eigenvalue below which a mode of the closure is "
                       "held at the guess during ICP and given no information (a canal axis: "
                       "the earlier pass does not measure it better than the estimate)")
                .Range(0.0, 1.0));
    v.Field("fit_radius_m", fit_radius_m,
            core::Spec("m", "inlier radius of the acceptance test").Min(0.01));
    v.Field("min_inlier_ratio", min_inlier_ratio,
            core::Spec("", "a closure is accepted when this fraction of the points fits")
                .Range(0.0, 1.0));
    v.Field(
        "max_correction_m", max_correction_m,
        core::Spec("m", "a closure that moves the estimate's guess farther is rejected").Min(0.0));
    v.Field(
        "max_rotation_deg", max_rotation_deg,
        core::Spec("deg", "a closure that rotates the estimate's guess more is rejected").Min(0.0));
    v.Field("information_inflation", information_inflation,
            core::Spec("", "the closure's information is divided by this").Min(1.0));
    v.Field("background", background,
            core::Spec("",
                       "register as a TBB task while the scans go on (the result goes to "
                       "the graph deliver_after_keyframes keyframes later); false: on the "
                       "scan's thread"));
    v.Field("batch_passes", batch_passes,
            core::Spec("",
                       "after the final batch, look for closures again at every stored keyframe "
                       "not closed yet (at most one a min_interval_s) from the batch's estimates "
                       "and solve the batch again with the new ones; at most this many times, "
                       "fewer when a pass finds none or the batch is not usable (0: off)")
                .Range(0, 100));
    v.Field("deliver_after_keyframes", deliver_after_keyframes,
            core::Spec("",
                       "a background closure is handed to the graph this many estimator "
                       "keyframes after it started (waiting for the task if it is not done: runs "
                       "repeat exactly); must be below backend.window_size (checked when the "
                       "frontend is built), and a few below it, or it reaches only the final "
                       "batch (counter relative_poses_batch_only)")
                .Range(1, 1000));
    v.Section("place_recognition", place_recognition,
              "candidates by place descriptor when the drift outgrew search_radius_m");
  }
};

/// What one attempt did (for counters and the log).
struct LoopAttempt {
  bool tried = false;                       ///< A candidate was registered.
  bool accepted = false;                    ///< The constraint is valid.
  bool failed = false;                      ///< The registration threw (reason says what).
  core::RelativePoseConstraint constraint;  ///< from = the earlier keyframe, to = the new one.
  double correction_m = 0.0;                ///< How far the registration moved the guess, m.
  double inlier_ratio = 0.0;                ///< Fit at fit_radius_m, 1.
  bool place_recognition = false;           ///< The candidate came from the place descriptor.
  std::string reason;                       ///< Why it was rejected (empty if accepted).
};

/// One registration to run, with everything it reads (owned): LoopCloser::Solve may run it
/// on another thread.
struct LoopJob {
  core::Timestamp from_ns = 0;          ///< The earlier keyframe (the submap's centre).
  core::Timestamp to_ns = 0;            ///< The new keyframe.
  std::vector<Eigen::Vector3d> source;  ///< The new keyframe's points, its body frame.
  std::vector<Eigen::Vector3d> submap;  ///< The earlier keyframes' points, from_ns's frame.
  core::SE3 guess;                      ///< T_from_to from the estimates.
  bool place_recognition = false;       ///< From the place descriptor (its limits apply).
  double max_correction_m = 0.0;        ///< The registration may move the guess this far, m.
  double max_rotation_deg = 0.0;        ///< And rotate it this much, deg.
};

/// Keyframe scans and the loop-closure search (see the file comment).
class LoopCloser {
 public:
  /// Current pose estimate of a keyframe (nullopt: unknown).
  using PoseOf = std::function<std::optional<core::SE3>(core::Timestamp)>;

  /// `point_sigma_m`: noise of one point-to-plane residual, m.
  LoopCloser(const LoopClosureOptions& options, double point_sigma_m);

  /// Stores the scan of a keyframe (body frame, m), downsampled at store_voxel_m; forgets the
  /// oldest keyframes while more than max_stored_points are kept. With place recognition and
  /// the keyframe's estimate, its descriptor (the points levelled by the estimate's roll and
  /// pitch) joins the place database.
  void AddKeyframe(core::Timestamp stamp, const std::vector<Eigen::Vector3d>& points_body,
                   const std::optional<core::SE3>& T_world_body = std::nullopt);
  /// Looks for a closure of keyframe `stamp` (stored before); `pose_of` gives the estimates.
  /// Prepare + Solve.
  LoopAttempt Detect(core::Timestamp stamp, const PoseOf& pose_of);
  /// The candidate search (rate limit, nearest earlier keyframe, submap): the registration to
  /// run, or nullopt when there is none now. An attempt counts from here (min_interval_s).
  std::optional<LoopJob> Prepare(core::Timestamp stamp, const PoseOf& pose_of);
  /// Registers a job and decides on it. Reads only the options: safe on another thread while
  /// this LoopCloser goes on storing keyframes.
  LoopAttempt Solve(const LoopJob& job) const;
  /// Solve that does not throw: a registration that throws becomes a failed attempt
  /// (LoopAttempt::failed, reason "failed: ..."), as an optional closure must not end a run.
  LoopAttempt TrySolve(const LoopJob& job) const;
  /// The drift bound of place matches: how far apart two keyframes' estimates may be, m (the
  /// guard's, loop::LoopGuard::MaxDriftM); unset: no bound.
  void SetDriftBound(std::function<double(core::Timestamp, core::Timestamp)> max_drift_m) {
    max_drift_m_ = std::move(max_drift_m);
  }
  /// Stored keyframes.
  std::size_t size() const { return keyframes_.size(); }
  /// The stored keyframes' stamps, oldest first.
  std::vector<core::Timestamp> Stamps() const;
  /// Forgets the last attempt's stamp (a second pass over the stored keyframes).
  void ResetRateLimit() {
    last_attempt_.reset();
    last_place_attempt_.reset();
  }
  /// Keyframes forgotten to stay within max_stored_points.
  std::size_t forgotten() const { return forgotten_; }

 private:
  // The stored keyframe at or before `newest` nearest to p_world within the search radius,
  // with its pose.
  std::optional<std::pair<core::Timestamp, core::SE3>> Nearest(const Eigen::Vector3d& p_world,
                                                               core::Timestamp newest,
                                                               const PoseOf& pose_of) const;
  // The points of `centre_stamp` and its neighbours (at or before `newest`) in its frame.
  std::vector<Eigen::Vector3d> Submap(core::Timestamp centre_stamp, const core::SE3& T_centre_world,
                                      core::Timestamp newest, const PoseOf& pose_of) const;
  // The keyframe the place descriptor matches (at or before `newest`), with T_from_to's guess.
  std::optional<std::pair<core::Timestamp, core::SE3>> Place(core::Timestamp stamp,
                                                             core::Timestamp newest,
                                                             const PoseOf& pose_of) const;

  const LoopClosureOptions options_;
  const double point_sigma_m_ = 0.05;
  std::map<core::Timestamp, std::vector<Eigen::Vector3f>> keyframes_;
  std::optional<core::Timestamp> last_attempt_;
  std::size_t stored_points_ = 0;
  std::size_t forgotten_ = 0;
  loop::ScanContextDatabase places_;
  // Per keyframe in places_: its index there and its levelling rotation (R_level_body).
  std::map<core::Timestamp, std::pair<std::size_t, Eigen::Quaterniond>> place_index_;
  std::function<double(core::Timestamp, core::Timestamp)> max_drift_m_;
  std::optional<core::Timestamp> last_place_attempt_;
};

}  // namespace fieldslam::frontends::lidar
