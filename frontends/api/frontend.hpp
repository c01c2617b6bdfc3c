#pragma once
/// The one interface every frontend implements, and what the estimator offers it.
///
/// A frontend turns raw measurements into measurements for the graph (core/graph_constraints.hpp)
/// and never sees the solver. The estimator (backends/estimator.hpp) hands it every measurement
/// of the time-ordered stream, tells it when it created a keyframe, and shows it the optimized
/// window. Adding a frontend means implementing Frontend in a folder of its own, declaring a
/// FrontendModule there (frontends/api/frontend_registry.hpp) and registering it with one line
/// (frontends/builtin_frontends.cpp); the estimator and the root config do not change.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/counters.hpp"
#include "core/error.hpp"
#include "core/geodesy.hpp"
#include "core/graph_constraints.hpp"
#include "core/keyframe_data.hpp"
#include "core/logger.hpp"
#include "core/map_data.hpp"
#include "core/measurements.hpp"
#include "core/state.hpp"
#include "core/units.hpp"

namespace fieldslam::frontends {

/// How the estimator's world relates to a geo-frame (ENU at the first good fix, or the local
/// metric frame of pre-converted fixes): p_geo = T_geo_world p_world at t_sensor = t_fix + dt.
struct GeoAlignment {
  bool yaw_only = false;       ///< Only yaw (and translation) free: the world is gravity-aligned.
  core::SE3 T_geo_world;       ///< Current estimate.
  double time_offset_s = 0.0;  ///< dt: sensor time of a fix = fix stamp + dt, s.
  bool estimate_time_offset = false;  ///< The backend refines dt.
  bool estimate_alignment = true;     ///< False: T_geo_world is fixed (world = geo-frame).
  double translation_sigma_m = 1.0;   ///< Uncertainty of the initial translation, m.
  double rotation_sigma_rad = 0.02;   ///< Uncertainty of the initial rotation, rad.
  /// Scale k of the geo-frame: p_geo = T_geo_world (k p_world). A log projected to a map grid
  /// (UTM, Mercator) measures ground distances times the projection's scale factor.
  double scale = 1.0;
  bool estimate_scale = false;  ///< The backend refines k (a shared block with a prior at 1).
  double scale_sigma = 0.01;    ///< 1 sigma of k's prior.

  /// A world position in the geo-frame.
  Eigen::Vector3d ToGeo(const Eigen::Vector3d& p_world) const {
    return T_geo_world * (scale * p_world);
  }
};

/// A pose in the world a frontend found before the first keyframe (a search over a saved map):
/// the first keyframe starts there, held by these sigmas instead of the gauge prior.
struct StartPose {
  core::SE3 T_world_body;
  double position_sigma_m = 1.0;    ///< 1 sigma of its position, m.
  double rotation_sigma_rad = 0.1;  ///< 1 sigma of its rotation, rad.
};

/// A start pose given in a config, [x y z (m) roll pitch yaw (deg)] (R = Rz Ry Rx); nullopt
/// when empty. Throws core::Error kConfig naming `key` for any other length.
inline std::optional<core::SE3> GivenStartPose(const std::vector<double>& v,
                                               const std::string& key) {
  if (v.empty()) return std::nullopt;
  if (v.size() != 6) {
    core::ErrorLocation at;
    at.key = key;
    throw core::Error(core::ErrorKind::kConfig, at,
                      "needs 6 numbers [x y z roll pitch yaw], not " + std::to_string(v.size()));
  }
  const Eigen::Quaterniond q = Eigen::AngleAxisd(core::DegToRad(v[5]), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(core::DegToRad(v[4]), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(core::DegToRad(v[3]), Eigen::Vector3d::UnitX());
  return core::SE3(q, Eigen::Vector3d(v[0], v[1], v[2]));
}

/// What a frontend may ask of and tell the estimator while it works.
class EstimatorContext {
 public:
  virtual ~EstimatorContext() = default;
  /// Best current estimate of the state at `stamp`: keyframes (and the frames between them)
  /// for the past, the motion model beyond the newest keyframe; nullopt before initialization.
  virtual std::optional<core::NavState> PredictState(core::Timestamp stamp) const = 0;
  /// True when the world is gravity-aligned (an IMU frontend runs).
  virtual bool GravityAligned() const = 0;
  /// Asks for a keyframe at `stamp`; the estimator's keyframe policy decides.
  virtual void ProposeKeyframe(core::Timestamp stamp) = 0;
  /// Reports the frontend's own odometry of the body at a frame (for per-frame outputs).
  virtual void ReportFramePose(core::Timestamp stamp, const core::SE3& T_odom_body) = 0;
  /// Hands the graph a measurement (core/graph_constraints.hpp): a relative pose or IMU interval
  /// between two keyframe stamps, a geo-frame position (the estimator brackets it with the
  /// keyframes around its clock-corrected time), the stereo camera of landmark observations
  /// (once, before the first) or a stereo landmark observation at a keyframe (tight visual
  /// coupling; the landmark enters once two keyframes observe it). Attached at the next keyframe.
  virtual void Add(const core::GraphConstraint& c) = 0;
  /// True when someone (a mapper) takes keyframe data: only then do frontends hand it.
  virtual bool WantsKeyframeData() const { return false; }
  /// Hands the data of the frame at `data.stamp_ns` (its deskewed scan); the estimator passes
  /// it on with the keyframe id if a keyframe is (or becomes) at that stamp, else drops it.
  virtual void AttachKeyframeData(core::KeyframeData data) { (void)data; }
  /// Sets (or resets) the world-to-geo alignment; the backend estimates it from then on.
  virtual void SetGeoAlignment(const GeoAlignment& alignment) = 0;
  /// The current alignment estimate; nullopt until a frontend set one.
  virtual std::optional<GeoAlignment> CurrentGeoAlignment() const = 0;
  /// Declares the WGS84 origin of the geo-frame (ENU), for geodetic outputs.
  virtual void SetGeoOrigin(const core::Geodetic& origin) = 0;
  /// The run's logger.
  virtual core::Logger& log() = 0;
};

/// A named frontend.
class Frontend {
 public:
  virtual ~Frontend() = default;
  /// The registered name ("imu", "gnss", "lidar", "visual", "odometry", ...).
  virtual std::string name() const = 0;
  /// Consumes one measurement of the stream; kinds it does not use are ignored.
  virtual void Consume(const core::Measurement& m, EstimatorContext& ctx) = 0;
  /// True once the frontend can contribute to the first keyframe (IMU: attitude known).
  virtual bool ReadyToStart() const { return true; }
  /// The initial state a frontend knows (IMU: gravity-aligned attitude, biases); else nullopt.
  virtual std::optional<core::NavState> InitialState() const { return std::nullopt; }
  /// How well InitialState's velocity is known, m/s (IMU: small after a still start, large
  /// when it had to start while moving).
  virtual double InitialVelocitySigma() const { return 0.1; }
  /// How well InitialState's gyro bias is known, rad/s per axis (IMU after a still start: the
  /// standard error of the window's mean rate); nullopt when the frontend has no estimate.
  virtual std::optional<double> InitialGyroBiasSigma() const { return std::nullopt; }
  /// The estimator created a keyframe at `stamp` after `previous` (nullopt for the first);
  /// constraints between the two go out now, through `ctx`.
  virtual void OnKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                          EstimatorContext& ctx) {
    (void)previous;
    (void)stamp;
    (void)ctx;
  }
  /// The window was optimized: its keyframe states, oldest first.
  virtual void OnOptimized(const std::vector<core::NavState>& window, EstimatorContext& ctx) {
    (void)window;
    (void)ctx;
  }
  /// Localization-only mode: where the body is in the map's world before the first keyframe,
  /// once the frontend found it (ReadyToStart stays false until then); else nullopt.
  virtual std::optional<StartPose> MapStartPose() const { return std::nullopt; }
  /// Sections this frontend adds to a saved map, by name (bytes: core/byte_codec.hpp), for its
  /// LoadMap in a later run; keyed by the keyframes' stamps (LiDAR: the keyframes' scans).
  virtual std::map<std::string, std::string> MapSections() const { return {}; }
  /// Localization-only mode (estimator.mode: localize): the map to register against without
  /// growing it; true when this frontend localizes on it (frontends without map data ignore it
  /// and return false). Throws core::Error kInput naming the map and the section when what the
  /// frontend needs is missing or malformed.
  virtual bool LoadMap(const core::LocalizationMap& map) {
    (void)map;
    return false;
  }
  /// A motion model: `from` propagated to `stamp` (IMU); nullopt when not a motion model.
  virtual std::optional<core::NavState> Propagate(const core::NavState& from,
                                                  core::Timestamp stamp) const {
    (void)from;
    (void)stamp;
    return std::nullopt;
  }
  /// The data ended: hand out what is still held (LiDAR: a scan waiting for the IMU samples
  /// of its sweep); relative poses added here go into the final batch.
  virtual void Finish(EstimatorContext& ctx) { (void)ctx; }
  /// After each usable final batch, with its estimates in ctx.PredictState: relative poses
  /// added here go into another batch solve, and this is called again after it, until a call
  /// adds none (LiDAR: the loop closures searched again from the batch's consistent estimate,
  /// at most lidar_frontend.loop_closure.batch_passes times).
  virtual void AfterBatch(EstimatorContext& ctx) { (void)ctx; }
  /// Counters for the run summary (accepted, rejected, ...); reading one never creates it.
  virtual core::Counters Diagnostics() const { return {}; }
};

}  // namespace fieldslam::frontends
