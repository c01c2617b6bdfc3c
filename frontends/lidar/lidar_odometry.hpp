#pragma once
/// LidarOdometry: LiDAR-only scan-to-map odometry (the KISS-ICP pipeline, Vizzo et al. 2023,
/// with fit checking and re-localization):
///
///   predict (external T_previous_current or constant velocity) -> preprocess + deskew ->
///   downsample -> register against the local map (adaptive radius) -> check the fit and
///   re-localize when poor -> [continuous time: re-register the sweep with its begin and end
///   pose, sweep_registration.hpp] -> information and degeneracy -> keyframe -> update the map.
///
/// Deskew models (`deskew_model`, scans with per-point time): `continuous_time` estimates each
/// sweep's own motion (begin and end pose, CT-ICP) after a rigid registration with the
/// predicted one; `constant_velocity` deskews with the previous interval's motion and
/// re-deskews `deskew_iterations` times with the estimated one. An externally propagated
/// motion over the sweep (MotionPrediction::T_stamp_at, e.g. the IMU) overrides both: each
/// return is deskewed with it and the scan is registered rigidly.
///
/// Bad input never stops it: a scan with a stamp not after the last one, no usable points or
/// no per-point time is reported through the logger (and in the result), and the prediction
/// bridges over skipped scans and gaps. Poses are T_map_scan at the scan stamp; the map frame
/// is the first scan's frame. The YAML section of the options is `lidar:`.

#include <tbb/task_arena.h>

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/logger.hpp"
#include "core/measurements.hpp"
#include "core/se3.hpp"
#include "frontends/lidar/adaptive_threshold.hpp"
#include "frontends/lidar/deskew.hpp"
#include "frontends/lidar/fit_monitor.hpp"
#include "frontends/lidar/keyframe_selector.hpp"
#include "frontends/lidar/local_map.hpp"
#include "frontends/lidar/preprocessor.hpp"
#include "frontends/lidar/registration.hpp"
#include "frontends/lidar/relocalizer.hpp"
#include "frontends/lidar/sweep_registration.hpp"

namespace fieldslam::frontends::lidar {

/// Everything LidarOdometry is tuned by (YAML section `lidar:`).
struct LidarOdometryOptions {
  PreprocessOptions preprocess;        ///< Crop and deskew.
  double source_voxel_m = 1.2;         ///< Downsampling of the registered points, m.
  double map_input_voxel_m = 0.3;      ///< Downsampling of the points added to the map, m.
  LocalMapOptions map;                 ///< The local map.
  RegistrationOptions registration;    ///< ICP.
  AdaptiveThresholdOptions threshold;  ///< Correspondence radius.
  RelocalizerOptions relocalizer;      ///< Poor-fit detection and recovery.
  KeyframeOptions keyframe;            ///< Keyframe policy.
  int num_threads = 0;                 ///< TBB threads; 0 = all cores.
  double max_gap_s = 1.0;              ///< Longer gaps between scans are reported, s.
  double max_correction_m = 5.0;       ///< A registration moving the pose farther from the
                                       ///< prediction is rejected (0: off), m.
  int min_points = 50;                 ///< Fewer usable points skip the scan, points.
  std::string deskew_model = "continuous_time";  ///< "continuous_time" | "constant_velocity".
  double deskew_begin_weight = 0.001;       ///< Continuous time: prior weight of the begin pose, 1.
  double deskew_velocity_weight = 0.01;     ///< Continuous time: prior weight of the mean
                                            ///< velocity since the last scan, 1.
  double deskew_gap_velocity_weight = 0.1;  ///< The same after a gap, 1.
  double sweep_voxel_m = 0.3;               ///< Continuous time: voxel of the sweep's points, m.
  int deskew_iterations = 2;                ///< Re-deskews with the estimated motion, count.
  double deskew_tolerance_m = 0.05;         ///< Re-deskew when it moves points farther, m.

  void Visit(core::ConfigVisitor& v) {
    v.Section("preprocess", preprocess, "range crop, NaN rejection and deskewing");
    v.Field("source_voxel_m", source_voxel_m,
            core::Spec("m", "voxel size of the downsampled points that are registered").Min(0.01));
    v.Field("map_input_voxel_m", map_input_voxel_m,
            core::Spec("m", "voxel size of the downsampled points added to the map").Min(0.01));
    v.Section("map", map, "the local voxel map registered against");
    v.Section("registration", registration, "the ICP loop and its diagnostics");
    v.Section("threshold", threshold, "adaptive correspondence threshold (KISS-ICP)");
    v.Section("relocalizer", relocalizer, "poor-fit detection and yaw-hypothesis recovery");
    v.Section("keyframe", keyframe, "keyframe selection");
    v.Field("num_threads", num_threads,
            core::Spec("", "threads of the registration; 0 = all cores").Range(0, 256));
    v.Field("max_correction_m", max_correction_m,
            core::Spec("m",
                       "a registration (or re-localization) that moves the pose farther than "
                       "this from the prediction is rejected as a tracking failure and the "
                       "prediction kept (a slide along a degenerate axis; 0: off)")
                .Min(0.0));
    v.Field("max_gap_s", max_gap_s,
            core::Spec("s", "gaps between scans longer than this are reported").Min(0.0));
    v.Field("deskew_model", deskew_model,
            core::Spec("",
                       "continuous_time: estimate each sweep's begin and end pose (its own "
                       "motion, CT-ICP); constant_velocity: deskew with the previous interval's "
                       "motion, then re-deskew with the estimated one")
                .Choices({"continuous_time", "constant_velocity"}));
    v.Field("deskew_begin_weight", deskew_begin_weight,
            core::Spec("",
                       "continuous_time: weight per match of the prior tying a sweep's begin "
                       "pose to the predicted one (previous sweep's end); 0 = none")
                .Min(0.0));
    v.Field("deskew_velocity_weight", deskew_velocity_weight,
            core::Spec("",
                       "continuous_time: weight per match of the prior that the sensor moves "
                       "over the sweep at its mean velocity since the last scan (not for the "
                       "scan after the first); 0 = none")
                .Min(0.0));
    v.Field("deskew_gap_velocity_weight", deskew_gap_velocity_weight,
            core::Spec("",
                       "continuous_time: deskew_velocity_weight for scans that do not follow "
                       "each other (a sensor read at a fraction of its rate), where the begin "
                       "pose is not tied to the last sweep's end; 0 = none")
                .Min(0.0));
    v.Field("sweep_voxel_m", sweep_voxel_m,
            core::Spec("m",
                       "continuous_time: voxel size of the downsampled points the sweep's begin "
                       "and end pose are registered with (at most map_input_voxel_m: those)")
                .Min(0.01));
    v.Field("deskew_iterations", deskew_iterations,
            core::Spec("",
                       "constant_velocity: re-deskew and re-register with the estimated motion "
                       "at most this often; continuous_time: rounds re-deskewing the first scan")
                .Range(0, 10));
    v.Field("deskew_tolerance_m", deskew_tolerance_m,
            core::Spec("m",
                       "re-deskew when the estimated motion moves points farther over "
                       "the sweep")
                .Min(0.0));
    v.Field("min_points", min_points,
            core::Spec("", "scans with fewer usable points are skipped").Min(6));
  }
};

/// What happened to one scan.
enum class ScanStatus {
  kFirst,      ///< First usable scan: it starts the map, pose = identity.
  kTracked,    ///< Registered from the prediction with a good fit.
  kRecovered,  ///< The predicted fit was poor; re-localization found a good one.
  kPoorFit,    ///< The fit stayed poor (a tracking failure); the best pose is reported.
  kSkipped,    ///< Not usable (stamp, no points); pose = prediction, state unchanged.
};

/// Name of a status ("tracked", ...).
const char* ToString(ScanStatus status);

/// The odometry's outcome for one scan.
struct OdometryResult {
  core::Timestamp stamp_ns = 0;              ///< Scan stamp, ns.
  ScanStatus status = ScanStatus::kSkipped;  ///< What happened.
  core::SE3 T_map_scan;                      ///< Estimated pose at the stamp.
  core::SE3 T_map_predicted;                 ///< The prediction registration started from.
  RegistrationResult registration;           ///< Final registration with hessian and degeneracy.
  FitQuality fit;                            ///< Fit of the final pose (inlier test).
  FitQuality predicted_fit;                  ///< Fit after registering from the prediction.
  double sigma_m = 0.0;                      ///< Adaptive threshold used, m.
  bool is_keyframe = false;                  ///< This scan became a keyframe.
  std::int64_t keyframe_id = -1;             ///< The keyframe the scan is anchored to.
  core::SE3 T_keyframe_scan;                 ///< Pose relative to that keyframe.
  std::size_t num_input = 0;                 ///< Returns in the scan.
  std::size_t num_kept = 0;                  ///< Returns after crop and NaN rejection.
  std::size_t num_source = 0;                ///< Points registered.
  bool deskewed = false;                     ///< Per-point time was applied.
  /// The deskewed points added to the map (scan frame at the stamp, map_input_voxel_m), m,
  /// when LidarOdometry::set_keep_points is on (loop closure); else empty.
  std::vector<Eigen::Vector3d> points;
  /// The scan's final deskew motion as knots (LiDAR pose at sweep_start_s + sweep_duration_s
  /// k / n relative to the stamp, k = 0..n), when LidarOdometry::set_keep_deskew is on
  /// (mappers); empty when off or when the scan was not deskewed.
  std::vector<core::SE3> sweep_knots;
  double sweep_start_s = 0.0;     ///< Time of the first knot after the stamp, s.
  double sweep_duration_s = 0.0;  ///< Time spanned by sweep_knots, s.
  std::string note;               ///< Why a scan was skipped or flagged (empty if fine).
  /// The registration may be wrong: the fit stayed poor, or well below the recent scans',
  /// after every recovery (FitMonitor); warned through the logger.
  bool suspect = false;
};

/// An external motion prediction for one scan (e.g. the IMU propagation of a LiDAR-inertial
/// estimator), all in the LiDAR frame.
struct MotionPrediction {
  /// Motion from the last registered scan's stamp to this scan's stamp; none: the odometry's
  /// own (constant velocity of the last sweep).
  std::optional<core::SE3> T_previous_current;
  /// Pose at stamp + t (s, over the sweep) relative to the pose at the stamp; set: every
  /// return is deskewed with it (sampled at 33 times per sweep) and the scan is registered
  /// rigidly, whatever deskew_model says.
  SweepMotionFn T_stamp_at;
};

/// The LiDAR-only odometry pipeline. Not thread-safe; one instance per sensor.
class LidarOdometry {
 public:
  /// A pipeline with `options`, reporting through `logger`.
  explicit LidarOdometry(const LidarOdometryOptions& options,
                         core::LoggerPtr logger = core::NullLogger());

  /// Processes one scan. `T_previous_current`: predicted motion since the last registered
  /// scan (e.g. IMU propagation); constant velocity when absent.
  OdometryResult RegisterScan(const core::LidarScan& scan,
                              const std::optional<core::SE3>& T_previous_current = std::nullopt);
  /// Processes one scan with an external motion prediction (see MotionPrediction).
  OdometryResult RegisterScan(const core::LidarScan& scan, const MotionPrediction& prediction);
  /// Applies revised keyframe poses (T_map_keyframe by id): re-places the map and the pose.
  void UpdateKeyframePoses(const std::map<std::int64_t, core::SE3>& T_map_keyframe);
  /// The same, with the revised pose of the last registered scan given (T_map_scan).
  void UpdateKeyframePoses(const std::map<std::int64_t, core::SE3>& T_map_keyframe,
                           const core::SE3& T_map_last);
  /// The local map's points for export (map frame, m).
  std::vector<Eigen::Vector3d> MapPoints() const { return local_map_.Points(); }
  /// The last registered pose T_map_scan.
  const core::SE3& pose() const { return last_pose_; }
  /// The local map.
  const LocalMap& local_map() const { return local_map_; }
  /// Forgets all state (map, velocity, keyframes).
  void Reset();
  /// Whether results carry the scan's deskewed points (OdometryResult::points; off by default).
  void set_keep_points(bool on) { keep_points_ = on; }
  /// Whether results carry the deskew motion (OdometryResult::sweep_knots).
  void set_keep_deskew(bool on) { keep_deskew_ = on; }
  /// The TBB arena of lidar.num_threads the odometry computes in (for related work, such as
  /// the frontend's loop-closure task).
  tbb::task_arena& arena() { return arena_; }

 private:
  OdometryResult Process(const core::LidarScan& scan, const MotionPrediction& prediction);
  // The timed path (continuous time or external sweep motion; lidar_odometry_sweep.cpp).
  void ProcessTimed(const core::LidarScan& scan, PreprocessedScan clean, double dt,
                    const MotionPrediction& prediction, const core::Vector6d& deskew_twist,
                    OdometryResult* result);
  // Continuous-time re-registration from the rigid result; true when it was accepted.
  bool RegisterSweep(const TimedPoints& source, const TimedPoints& checked,
                     const core::Vector6d& twist, const SweepPrior& prior, OdometryResult* result,
                     core::Vector6d* sweep_twist);
  void RebuildFirstScanMap(const core::Vector6d& twist);
  // With keep_deskew_: the deskew motion into the result (lidar_odometry_sweep.cpp).
  void KeepDeskew(std::vector<core::SE3> knots, double start_s, double end_s,
                  OdometryResult* result) const;
  bool CheckStamp(const core::LidarScan& scan, OdometryResult* result);
  // When the registration from the prediction is followed by the recoveries.
  enum class Recovery {
    kWhenPoor,         // a poor fit (where a later stage refines it: the monitor holds final fits)
    kWhenPoorOrBelow,  // a poor fit or one well below the recent scans' (FitMonitor)
    kAlways,           // every time (a retry)
  };
  void RegisterAndRecover(const std::vector<Eigen::Vector3d>& source, OdometryResult* result,
                          Recovery recovery = Recovery::kWhenPoorOrBelow);
  // The continuous-time path's registration: rigid (with recovery), then the sweep's motion.
  struct SweepAttempt {
    core::Vector6d sweep_twist = core::Vector6d::Zero();
    bool accepted = false;  // the sweep's own motion was accepted
  };
  SweepAttempt RegisterRigidThenSweep(const TimedPoints& map_timed, const TimedPoints& source_timed,
                                      double dt, const MotionPrediction& prediction,
                                      const core::Vector6d& deskew_twist, Recovery recovery,
                                      OdometryResult* result);
  // The recoveries of a poor or suspect registration (lidar_odometry_recover.cpp): the
  // relocalizer's yaw hypotheses and a registration against the previous scan.
  void Recover(const std::vector<Eigen::Vector3d>& source, RegistrationResult* reg,
               OdometryResult* result);
  bool RecoverFromPreviousScan(const std::vector<Eigen::Vector3d>& source, const core::SE3& guess,
                               RegistrationResult* reg);
  // Sets result->suspect (and warns) or feeds the fit to the monitor.
  void FlagSuspect(OdometryResult* result);
  void ReplaceFirstScan(double dt, const std::vector<Eigen::Vector3d>& source,
                        OdometryResult* result);
  void UpdateState(const std::vector<Eigen::Vector3d>& map_points, std::int64_t stamp_ns,
                   OdometryResult* result);
  void Skip(const std::string& note, OdometryResult* result);

  LidarOdometryOptions options_;
  core::LoggerPtr logger_;
  bool keep_points_ = false;
  bool keep_deskew_ = false;
  tbb::task_arena arena_;
  LocalMap local_map_;
  AdaptiveThreshold threshold_;
  KeyframeSelector keyframes_;
  bool initialized_ = false;
  bool warned_no_point_time_ = false;
  bool velocity_known_ = false;  // A motion between two registered scans was estimated.
  core::Timestamp last_stamp_ns_ = 0;
  core::SE3 last_pose_;
  core::Vector6d twist_ = core::Vector6d::Zero();        // Body twist (m/s, rad/s), scan frame.
  core::Vector6d sweep_twist_ = core::Vector6d::Zero();  // Last sweep's own (continuous time).
  std::int64_t keyframe_id_ = -1;
  core::Timestamp keyframe_stamp_ns_ = 0;
  std::optional<core::LidarScan> first_scan_;  // Kept until its motion is known (re-deskew).
  FitMonitor monitor_;
  bool external_prediction_ = false;  // The current scan's motion comes from outside (IMU).
  bool stop_on_cycle_ = false;        // As configured (registration.stop_on_cycle).
  std::vector<Eigen::Vector3d> previous_points_;  // The last scan's map points, its frame, m.
};

}  // namespace fieldslam::frontends::lidar
