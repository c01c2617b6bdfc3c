#pragma once
/// The LiDAR frontend of the estimator: LidarOdometry (scan-to-map) per scan, and per keyframe
/// pair the relative pose with the registration's information.
///
/// Frames: the estimator's body frame; the LiDAR is at T_body_lidar (calibration). Per scan,
/// the prediction is the estimator's motion model (IMU propagation when an IMU runs, mapped
/// into the LiDAR frame), else LidarOdometry's constant velocity. The odometry
/// T_odom_body = T_body_lidar T_map_scan T_body_lidar^-1 is reported as the frame pose.
///
/// IMU deskew (`imu_deskew`): a scan's stamp is the start of its sweep (core::LidarScan), so
/// when it is consumed the IMU samples of the sweep have not arrived. With an IMU running (the
/// world gravity-aligned, a propagation at the stamp) a scan with per-point time is held: its
/// keyframe is proposed at once (the IMU interval must end at the stamp, before later samples
/// go in), and it is registered when a measurement stamped past the sweep's end arrives, when
/// the next scan arrives, or at Finish (end of the data), with each return deskewed by the IMU
/// propagation at its time (LidarOdometry's MotionPrediction::T_stamp_at). Its frame pose and
/// the relative poses of keyframes at or after it follow then (the estimator attaches them at
/// its next keyframe). Scans without per-point time, sweeps longer than
/// `imu_deskew_max_sweep_s`, runs without an IMU and the time before its initialization keep
/// LidarOdometry's own deskew model (`lidar.deskew_model`).
///
/// Information of the relative pose a -> b handed to the graph: the point-to-plane Hessian H of
/// b's registration (tangent (rho, phi) on the right, 1/m^2; registration.hpp) divided by the
/// point noise sigma^2 and by `information_inflation` (neighbouring point residuals are not
/// independent: without it a scan of thousands of planes claims millimetres; inside a logged
/// degenerate stretch by `degenerate_information_inflation`, since there the solved modes'
/// errors are correlated from scan to scan as well), expressed in the
/// factor's tangent [dt in a, dphi] by rotating rho into a, and projected onto the
/// well-constrained 6x6 modes of the degeneracy report, the same modes ICP's solution
/// remapping solved (degeneracy.hpp): along a mode ICP held at the prediction (a canal or
/// corridor axis with its coupled yaw, the plane of an open field) the LiDAR keeps only a weak
/// configured sigma (so the IMU or GNSS decide there, the prediction is not handed back as a
/// measurement, and a LiDAR-only run is still held), and the log says so. The modes are
/// projected jointly: a split translation/rotation projection leaks the coupled canal mode
/// through the cross terms.
///
/// Loop closure (`loop_closure`, frontends/lidar/loop_closure.hpp): each keyframe's deskewed
/// scan is kept (body frame); when a keyframe comes back near earlier ones, a relative pose
/// from the earlier keyframe goes out too ("lidar_loop"). The estimator holds an earlier
/// keyframe that left the window at its estimate (a prior on the new one) and keeps the
/// constraint for the final batch. With `loop_closure.background` the registration runs as a
/// TBB task and its result goes out `deliver_after_keyframes` keyframes later (waiting for
/// it if needed: the same data give the same graph).

#include <tbb/task_group.h>

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/se3.hpp"
#include "frontends/api/frontend.hpp"
#include "frontends/api/frontend_registry.hpp"
#include "frontends/api/map_track.hpp"
#include "frontends/lidar/lidar_odometry.hpp"
#include "frontends/lidar/loop_closure.hpp"
#include "frontends/lidar/map_localizer.hpp"

namespace fieldslam::frontends::lidar {

/// How the registration becomes a measurement for the graph (`lidar_frontend:` section).
struct LidarFrontendOptions {
  /// A degenerate stretch ends after this many well-constrained scans in a row.
  static constexpr int kWellConstrainedStreak = 10;

  double point_sigma_m = 0.05;  ///< Noise of one point-to-plane residual, m.
  /// Divides the information (correlated residuals), outside degenerate stretches.
  double information_inflation = 3.0;
  /// The same inside a degenerate stretch.
  double degenerate_information_inflation = 100.0;
  bool use_imu_prediction = true;  ///< Predict with the IMU when one runs.
  /// Left along a degenerate translation, m. A held mode hands the prediction back: at 1 m per
  /// scan (ten a second) it kept a wrong IMU velocity along the simulated canal
  /// (docs/LIDAR_CANAL.md).
  double degenerate_translation_sigma_m = 10.0;
  double degenerate_rotation_sigma_deg = 5.0;  ///< Left about a degenerate axis, deg.
  bool imu_deskew = true;                      ///< Deskew with the IMU propagation (held scans).
  double imu_deskew_max_sweep_s = 0.5;         ///< Longer sweeps keep the odometry's model, s.
  bool map_from_optimized = false;             ///< Re-place the local map with the window's poses.
  bool map_scans = true;                       ///< Keep each keyframe's scan for the saved map.
  double map_scan_voxel_m = 0.5;               ///< Those scans downsampled at this voxel edge, m.
  int map_max_points = 20000000;     ///< Beyond, later keyframes' scans are not kept (12 B each).
  LoopClosureOptions loop_closure;   ///< Registration against earlier passes.
  MapLocalizerOptions localization;  ///< Registration against a saved map.

  void Visit(core::ConfigVisitor& v) {
    v.Field("point_sigma_m", point_sigma_m,
            core::Spec("m", "noise of one point-to-plane residual").Min(1e-4));
    v.Field("information_inflation", information_inflation,
            core::Spec("",
                       "the registration information is divided by this "
                       "(neighbouring residuals are correlated); outside degenerate stretches")
                .Min(1.0));
    v.Field("degenerate_information_inflation", degenerate_information_inflation,
            core::Spec("",
                       "the same inside a degenerate stretch (from a scan with a held mode to "
                       "the " +
                           std::to_string(kWellConstrainedStreak) +
                           "th well-constrained scan in a row), where the errors of the solved "
                           "modes are correlated too (docs/LIDAR_CANAL.md)")
                .Min(1.0));
    v.Field("degenerate_translation_sigma_m", degenerate_translation_sigma_m,
            core::Spec("m",
                       "weak 1-sigma kept along a degenerate translation direction, where the "
                       "registration only hands the prediction back (the IMU or GNSS decide "
                       "there)")
                .Min(1e-3));
    v.Field("degenerate_rotation_sigma_deg", degenerate_rotation_sigma_deg,
            core::Spec("deg", "weak 1-sigma kept about a degenerate rotation axis").Min(1e-3));
    v.Field("use_imu_prediction", use_imu_prediction,
            core::Spec("", "start each registration from the IMU propagation when an IMU runs"));
    v.Field("imu_deskew", imu_deskew,
            core::Spec("",
                       "when an IMU runs, deskew each return with the IMU propagation at its "
                       "time (the scan is held until the sweep's IMU samples arrived); else "
                       "lidar.deskew_model"));
    v.Field("imu_deskew_max_sweep_s", imu_deskew_max_sweep_s,
            core::Spec("s",
                       "scans whose per-point times span longer than this are not held for the "
                       "IMU deskew (lidar.deskew_model instead)")
                .Min(0.0));
    v.Field("map_from_optimized", map_from_optimized,
            core::Spec("",
                       "after each window solve, re-place the local map (one chunk per scan) "
                       "and the frames not yet handed out with the optimized poses, so the map "
                       "follows the fused estimate, not the LiDAR's own drift (measured worse on "
                       "the simulated canal with the IMU; docs/LIDAR.md)"));
    v.Field("map_scans", map_scans,
            core::Spec("",
                       "keep each keyframe's deskewed scan (downsampled) for the saved map "
                       "(the section a later run in estimator.mode localize registers against)"));
    v.Field("map_scan_voxel_m", map_scan_voxel_m,
            core::Spec("m", "the saved map's scans are downsampled at this voxel edge").Min(0.01));
    v.Field("map_max_points", map_max_points,
            core::Spec("",
                       "points the saved map's scans hold at most (12 bytes each in memory); "
                       "later keyframes' scans are not kept, with a warning")
                .Min(0));
    v.Section("loop_closure", loop_closure,
              "keyframes registered against the earlier keyframes of the same place");
    v.Section("localization", localization,
              "estimator.mode localize: registration of the keyframes against the saved map "
              "(docs/LOCALIZATION.md)");
  }
};

/// LidarScans -> relative poses between keyframes (scan-to-map odometry).
class LidarFrontend final : public Frontend {
 public:
  LidarFrontend(const LidarOdometryOptions& odometry, const LidarFrontendOptions& options,
                const core::SE3& T_body_lidar, core::LoggerPtr logger);
  /// Waits for a background loop-closure attempt still running.
  ~LidarFrontend() override;
  LidarFrontend(const LidarFrontend&) = delete;
  LidarFrontend& operator=(const LidarFrontend&) = delete;

  std::string name() const override { return "lidar"; }
  void Consume(const core::Measurement& m, EstimatorContext& ctx) override;
  void OnKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                  EstimatorContext& ctx) override;
  /// Registers a scan still held for its IMU deskew.
  void Finish(EstimatorContext& ctx) override;
  void AfterBatch(EstimatorContext& ctx) override;
  /// Localization-only mode: false until the first scan was found in the map.
  bool ReadyToStart() const override { return !localizer_ || track_.start().has_value(); }
  std::optional<StartPose> MapStartPose() const override;
  /// "lidar_keyframe_scans": each keyframe's deskewed scan (body frame), map_scan_voxel_m.
  std::map<std::string, std::string> MapSections() const override;
  /// Builds the fixed map from the map's "lidar_keyframe_scans" (kInput when it has none or it
  /// is malformed; kConfig for inconsistent lidar_frontend.localization options).
  bool LoadMap(const core::LocalizationMap& map) override;
  /// With map_from_optimized: re-places the map's keyframes in the window's time span with
  /// the optimized poses (relative to the window's oldest registered keyframe).
  void OnOptimized(const std::vector<core::NavState>& window, EstimatorContext& ctx) override;
  core::Counters Diagnostics() const override { return counts_; }
  /// The local map (LiDAR odometry frame), for export.
  std::vector<Eigen::Vector3d> MapPoints() const { return odometry_.MapPoints(); }

 private:
  struct Frame {
    core::SE3 T_odom_body;
    core::Matrix6d information = core::Matrix6d::Zero();  // [rho (body), phi], scaled
  };

  /// A scan waiting for the IMU samples of its sweep.
  struct Held {
    std::shared_ptr<const core::LidarScan> scan;
    std::optional<core::SE3> T_previous_current;  // prediction taken when it was consumed
    double sweep_s = 0.0;                         // latest per-point time, s
    core::Timestamp sweep_end_ns = 0;
  };

  bool ShouldHold(const core::LidarScan& scan, double sweep_s, EstimatorContext& ctx);
  void Release(EstimatorContext& ctx);
  // The IMU-propagated sweep motion (LiDAR frame, relative to the stamp); empty if unavailable.
  SweepMotionFn ImuSweepMotion(const core::LidarScan& scan, double sweep_s,
                               EstimatorContext& ctx) const;
  void Register(const std::shared_ptr<const core::LidarScan>& scan,
                const MotionPrediction& prediction, bool propose, EstimatorContext& ctx);
  // Hands a registered scan and the motion it was deskewed with to the mappers.
  // One debug line per scan: status, registration and fit.
  void LogScan(const OdometryResult& r, EstimatorContext& ctx) const;
  void AttachScan(const std::shared_ptr<const core::LidarScan>& scan, const OdometryResult& r,
                  EstimatorContext& ctx) const;
  // Hands out the relative poses of keyframe pairs whose scans are all registered.
  void EmitReady(EstimatorContext& ctx);
  void Emit(core::Timestamp previous, core::Timestamp stamp, EstimatorContext& ctx);
  // Stores keyframe `stamp`'s scan for loop closure, hands out a finished background closure
  // that is due and starts the next attempt (on the worker, or here).
  void CloseLoop(core::Timestamp stamp, const std::vector<Eigen::Vector3d>& points,
                 EstimatorContext& ctx);
  // A keyframe's registered scan (body frame): kept for the saved map, registered against the
  // loaded one, or stored for loop closure (lidar_frontend_map.cpp).
  void OnKeyframeScan(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                      EstimatorContext& ctx);
  // Localization-only mode, until a scan is found in the map; true: propose this scan.
  bool FindStart(core::Timestamp stamp, std::vector<Eigen::Vector3d> points_body,
                 EstimatorContext& ctx);
  // Found, the estimator not started yet (the IMU initializing): moves the start to the newest
  // scan with the odometry, so the first keyframe starts where the body is.
  void CarryStart(core::Timestamp stamp);
  // Finds the first scan in the map (a given pose, a GNSS position, or the global search).
  void TryStart(core::Timestamp stamp, const std::vector<Eigen::Vector3d>& points_body,
                EstimatorContext& ctx);
  // Registers a keyframe's scan against the map and hands its pose to the graph.
  void LocalizeKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                        const std::vector<Eigen::Vector3d>& points_body, EstimatorContext& ctx);
  // Where keyframe `stamp` should be in the map (MapTrack::Guess with the odometry's motion).
  std::optional<core::SE3> MapGuess(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                                    EstimatorContext& ctx) const;
  void NoteFit(const MapFit& fit);
  // Counts, logs and hands out one attempt's result.
  void Deliver(const LoopAttempt& attempt, EstimatorContext& ctx);
  // Waits for the background attempt and hands out its result.
  void DeliverPending(EstimatorContext& ctx);

  LidarOdometry odometry_;
  LidarFrontendOptions options_;
  core::SE3 T_body_lidar_;
  bool deskew_enabled_ = true;  // lidar.preprocess.deskew
  std::optional<Held> held_;
  std::vector<std::pair<core::Timestamp, core::Timestamp>> pending_keyframes_;
  bool warned_long_sweep_ = false;
  bool warned_no_imu_motion_ = false;
  std::map<core::Timestamp, Frame> frames_;
  std::map<std::int64_t, core::Timestamp> map_keyframes_;  // odometry keyframe id -> scan stamp
  LoopCloser loop_;
  loop::LoopGuard loop_guard_;  // place-recognition closures wait here until consistent
  // The latest scans' deskewed points (body frame), until their keyframe is decided (loop_).
  std::map<core::Timestamp, std::vector<Eigen::Vector3d>> scan_points_;
  // The background attempt (loop_closure.background): a TBB task in the odometry's arena (the
  // library starts no threads of its own) that reads loop_job_ and writes loop_result_, which
  // nothing else touches until the wait (declared before the task group: they outlive it);
  // estimator keyframes since it started. The destructor waits for it.
  LoopJob loop_job_;
  LoopAttempt loop_result_;
  std::unique_ptr<tbb::task_group> loop_task_ = std::make_unique<tbb::task_group>();
  bool loop_pending_ = false;
  std::set<core::Timestamp> loop_closed_;  // Keyframes with an accepted closure (the newer one).
  int batch_passes_ = 0;                   // AfterBatch calls that searched.
  int loop_pending_age_ = 0;
  std::optional<core::Timestamp> last_stamp_;
  core::Counters counts_;
  // The saved map: the keyframes' scans kept for it (mapping), or the loaded one with the
  // localization's state (estimator.mode: localize).
  std::vector<std::pair<core::Timestamp, std::vector<Eigen::Vector3f>>> map_scans_;
  std::unique_ptr<MapLocalizer> localizer_;
  MapTrack<MapFit> track_{"lidar", "scan"};
  bool first_keyframe_ = false;      // the estimator has started
  std::size_t map_scan_points_ = 0;  // points kept in map_scans_
  bool was_degenerate_ = false;      // in a degenerate stretch (as logged)
  int well_constrained_streak_ = 0;  // well-constrained scans in a row
  int stretch_scans_ = 0;            // scans since the degenerate stretch began
  int stretch_degenerate_ = 0;       // of which degenerate
};

/// The lidar frontend as a module: name, config sections, factory (registered in
/// frontends/builtin_frontends.cpp).
FrontendModule Module();

}  // namespace fieldslam::frontends::lidar
