#pragma once
/// fieldslam::api::System: fieldslam as the localization backend of your own program. Build it
/// from an experiment config (the same YAML `fieldslam run` reads) and the sensors'
/// calibration, push measurements as they arrive, read the newest state at IMU rate, subscribe
/// to the optimized keyframes (with their revisions from loop closures and GNSS), and finish.
///
/// Thread-safety: every call may come from any thread; calls are serialized inside (one mutex),
/// so Push from a sensor thread and Latest from a control thread need no locking of their own.
/// Latest waits for a call in progress: a Push (its keyframe solve, milliseconds) or Finish
/// (the final batch); never for the online global graph, which has a worker thread of its own.
///
/// Errors: only core::Error (kConfig for a bad config, kInvalidArgument for a rejected
/// measurement or a call after Finish). Nothing is printed: messages go to the injected
/// core::Logger.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/calibration.hpp"
#include "core/logger.hpp"
#include "core/measurements.hpp"
#include "core/pose_bus.hpp"
#include "core/state.hpp"

namespace fieldslam::api {

/// How the estimate stands.
enum class TrackingStatus {
  kInitializing,  ///< No keyframe yet (the IMU's still period, the first scans).
  kTracking,      ///< Keyframes keep coming and the newest is well constrained.
  kDegenerate,    ///< The newest motion (or, localizing, its registration against the saved
                  ///< map) is poorly constrained along some direction.
  kLost,  ///< No keyframe for SystemOptions::lost_after_s of newer measurements, or not found in
          ///< the saved map any more (localization-only mode).
};

/// "initializing", "tracking", "degenerate", "lost".
const char* ToString(TrackingStatus status);

/// Localization-only mode (estimator.mode: localize): how the newest keyframe's registration
/// against the saved map went.
struct MapQuality {
  /// Fraction of the scan within the fit radius of the map (LiDAR), or of the descriptor
  /// matches that are PnP inliers (stereo), 1.
  double inlier_ratio = 0.0;
  /// 1 sigma of the registration's weakest direction (infinite: a direction the map does not
  /// constrain, such as a featureless canal's axis), m.
  double weakest_sigma = 0.0;
  bool good = false;  ///< The newest fit passed (else no map pose went to the graph for it).
  bool lost = false;  ///< Poor fits in a row: the whole map is being searched.
  /// Points (LiDAR) or stereo features (visual) of the loaded map (fixed: it is not grown).
  double map_points = 0.0;
};

/// The newest state: what a controller reads.
struct LatestState {
  TrackingStatus status = TrackingStatus::kInitializing;
  std::string reason;  ///< Why the status is not kTracking (empty when it is).
  /// The state at `state.stamp_ns`: the newest IMU sample's stamp (propagated from the newest
  /// keyframe) when an IMU runs, else the newest measurement's; placed like the published
  /// keyframes. Default-constructed while initializing.
  core::NavState state;
  /// The newest keyframe's marginal covariance, tangent [dt (m), dphi (rad)] (zero unknown).
  core::Matrix6d covariance = core::Matrix6d::Zero();
  std::int64_t keyframe_id = -1;           ///< The newest keyframe (-1 while initializing).
  std::optional<MapQuality> localization;  ///< Set while localizing on a saved map.
};

/// One mapper's layers as written by System::WriteLayers.
struct LayerFiles {
  std::string mapper;                     ///< Mapper name ("point_map", "water").
  std::vector<std::string> files;         ///< Paths written.
  std::map<std::string, double> figures;  ///< The layer's figures by key ("mean_width_m").
};

/// One file of a saved map's layers (System::MapLayers), byte for byte.
struct MapLayer {
  std::string mapper;  ///< The mapper that wrote it ("water").
  std::string name;    ///< Its file name ("water_path.csv").
  std::string bytes;   ///< Its content.
};

/// How to build a System.
struct SystemOptions {
  std::string config;                           ///< Experiment YAML (configs/*.yaml).
  std::vector<std::string> overrides;           ///< key=value, applied after the file.
  core::SensorRigCalibration calibration;       ///< Extrinsics, stereo rig, IMU noise.
  core::LoggerPtr logger = core::NullLogger();  ///< Where the library's messages go.
  double lost_after_s = 2.0;  ///< kLost once measurements run this far past the newest keyframe, s.
  /// kDegenerate when the motion between the two newest keyframes is this uncertain along its
  /// weakest direction (1 sigma), m: the scene does not constrain it (a straight canal's axis).
  double degenerate_sigma_m = 0.1;
};

/// A recorded dataset folder (any layout `fieldslam run` reads: KITTI, EuRoC/ASL, scan
/// folders, the simulator's) as one time-ordered measurement stream, read with the `dataset:`
/// section of `config`: for programs that replay a recording through a System.
/// Not thread-safe (one reader).
class Recording {
 public:
  /// Opens the folder; throws core::Error (kConfig, kNotFound, kInput) naming what is wrong.
  Recording(const std::string& dataset_dir, const std::string& config,
            core::LoggerPtr logger = core::NullLogger());
  ~Recording();
  Recording(const Recording&) = delete;
  Recording& operator=(const Recording&) = delete;
  /// The next measurement; nullopt at the end.
  std::optional<core::Measurement> Next();
  /// The sensors' calibration the folder carries (for SystemOptions::calibration).
  const core::SensorRigCalibration& calibration() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The estimator behind one call surface.
class System {
 public:
  /// Loads the config (frontends, backend, keyframe policy) and builds the estimator; with
  /// estimator.mode localize, reads the saved map estimator.map to localize on (it is not
  /// grown: docs/LOCALIZATION.md). Throws core::Error kConfig for a bad file, key or value, or
  /// an unknown frontend; kNotFound, kIo or kInput for the map.
  explicit System(const SystemOptions& options);
  ~System();
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  /// Hands one measurement to the estimator. Each stream (imu, lidar, stereo, gnss, odometry,
  /// ...) must come in increasing stamps, and no measurement may be older than the newest of
  /// any stream by more than estimator.max_stamp_regression_s: otherwise it is rejected with a
  /// core::Error (kInvalidArgument) that names both stamps, and the state does not change.
  /// Also kInvalidArgument after Finish. Label and colour images (LabelImage, ColorImage) go
  /// to the mappers that take them (the semantic mapper), not to the estimator; they may come
  /// later than other streams (only their own stream's order is checked).
  void Push(const core::Measurement& m);
  /// The newest state with its covariance and status.
  LatestState Latest() const;
  /// A mailbox of the optimized keyframes: each keyframe's newest revision (core/pose_bus.hpp).
  std::shared_ptr<core::PoseSubscription> Subscribe();
  /// Ends the stream: the final batch solve, then the subscriptions close. Later Push calls are
  /// rejected; a second Finish does nothing.
  void Finish();
  /// Writes the map (io/map_file.hpp: every keyframe's pose as last published on the PoseBus,
  /// its covariance, the georeference, the LiDAR's keyframe scans and the stereo keyframes'
  /// features, and the layers WriteLayers wrote after Finish) to `path` atomically; after
  /// Finish the final batch's poses. While localizing, the loaded map as it was read. Throws
  /// kIo.
  void SaveMap(const std::string& path) const;
  /// Feeds the mappers of the config's mapping.mappers (docs/MAPPERS.md) until Finish: blocks,
  /// so call it from a thread of yours. Without it, each Push feeds them on the calling thread
  /// (their work then adds to Push's latency). Returns at once when no mapper runs or after
  /// Finish.
  void ServeMappers();
  /// Places every mapper's layers with the newest poses and writes their files into the
  /// folder `dir` (it must exist). After Finish, the final layers (it waits for ServeMappers to
  /// return), which SaveMap then includes; before, a snapshot of the layers so far while the
  /// mappers go on (it waits for the feeding round under way; Push waits for it only when the
  /// mappers are fed on the pushing thread). Throws kIo when a file cannot be written. Empty
  /// when no mapper runs.
  std::vector<LayerFiles> WriteLayers(const std::string& dir);
  /// The live layers: blocks until the mappers took keyframe data or pose revisions after
  /// revision `seen` (a loop closure, a GNSS correction re-places what they hold), Finish, or
  /// `timeout_s`; returns the newest revision (0 before any, and always 0 without mappers).
  /// Then WriteLayers gives the layers of that revision or a newer one. Any thread.
  std::uint64_t WaitForLayers(std::uint64_t seen, double timeout_s) const;
  /// While localizing, the loaded map's layers (those of its mapping run); else the files of
  /// the last WriteLayers after Finish (what SaveMap includes).
  std::vector<MapLayer> MapLayers() const;
  /// One pose per frame a frontend reported, on the optimized keyframes (final after Finish).
  core::Trajectory Trajectory() const;
  /// Measurements pushed and accepted.
  std::uint64_t accepted() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fieldslam::api
