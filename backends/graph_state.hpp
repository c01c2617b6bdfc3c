#pragma once
/// The one owner of the graph's state (in the spirit of OpenVINS's State + StateHelper): every
/// keyframe's state and the parameter blocks the solvers optimize in place, the shared blocks
/// (geo alignment, clock offset, extrinsics), the landmarks' inverse depths, the frames a
/// frontend reported, the geo-frame's alignment settings and origin, and the archive of every
/// factor and GNSS position a global solve reads.
///
/// Everything that changes a state goes through the mutators here. The sliding window
/// (sliding_window.hpp) is the active subset of these blocks plus its marginalization prior: its
/// Ceres problem points into this object's blocks, so a window solve writes the estimates here.
/// A global solve works on a copy (CopyForSolve) and writes back only when its result is usable
/// (Commit), so a failed or interrupted solve never leaves half-moved keyframes.
///
/// Not thread-safe: the estimator's thread owns it; readers get copies (the PoseBus).

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "backends/sliding_window_types.hpp"
#include "core/graph_constraints.hpp"
#include "core/pose_bus.hpp"
#include "core/state.hpp"
#include "factors/parameter_layout.hpp"
#include "frontends/api/frontend.hpp"

namespace fieldslam::backends {

/// One keyframe as the run goes.
struct KeyframeRecord {
  std::int64_t id = 0;                   ///< Keyframe id.
  core::NavState state;                  ///< Newest estimate (stamp included).
  std::optional<core::SE3> T_odom_body;  ///< The reporting frontend's odometry at the stamp.
  int revision = -1;                     ///< Last published revision.
  core::SE3 published;                   ///< Pose of that revision.
  core::Matrix6d covariance = core::Matrix6d::Zero();  ///< Last window marginal, [dt, dphi].
  /// The online global graph's pose once the keyframe left the window (global_graph.hpp).
  std::optional<core::SE3> T_world_body_global;
};

/// What the geo alignment's blocks are and how far the window has held them.
struct GeoAlignmentState {
  frontends::GeoAlignment settings;          ///< As a frontend set it; values live in the blocks.
  bool changed = false;                      ///< Set since the last keyframe attached it.
  bool in_window = false;                    ///< Its blocks and prior are in the graph.
  double path_m = 0.0;                       ///< Path of the newest keyframe since it entered, m.
  std::optional<Eigen::Vector3d> path_last;  ///< Last position counted.
  bool held = false;                         ///< The window holds it fixed.
};

/// Keyframes, shared blocks, landmarks, frames and the factor archive.
class GraphState {
 public:
  // --- keyframes -------------------------------------------------------------------------
  /// Adds a keyframe with the next id (ids increase with time); returns the id.
  std::int64_t AddKeyframe(const core::NavState& state);
  /// Adds a keyframe with a chosen id above every earlier one (a window or solve of its own,
  /// tests). Throws kInvalidArgument otherwise.
  void InsertKeyframe(std::int64_t id, const core::NavState& state);
  /// Sets a keyframe's state (its blocks repacked). Throws kInvalidArgument for an unknown id.
  void SetState(std::int64_t id, const core::NavState& state);
  /// Unpacks a keyframe's blocks into its state after a solve wrote them.
  void PullState(std::int64_t id);
  /// Sets a keyframe's marginal covariance.
  void SetCovariance(std::int64_t id, const core::Matrix6d& covariance);
  /// Whether a keyframe exists.
  bool HasKeyframe(std::int64_t id) const { return keyframes_.count(id) > 0; }
  /// A keyframe; throws kInvalidArgument for an unknown id.
  const KeyframeRecord& Keyframe(std::int64_t id) const;
  /// The newest keyframe; throws kInvalidArgument when there is none.
  const KeyframeRecord& Newest() const;
  /// Number of keyframes.
  std::size_t size() const { return keyframes_.size(); }
  bool empty() const { return keyframes_.empty(); }
  /// The keyframe at a stamp.
  std::optional<std::int64_t> IdAt(core::Timestamp stamp) const;
  /// Keyframe ids by stamp.
  const std::map<core::Timestamp, std::int64_t>& IdsByStamp() const { return id_of_stamp_; }
  /// The id the next AddKeyframe gives.
  std::int64_t next_id() const { return next_id_; }

  // --- frames of the reporting frontend --------------------------------------------------
  /// Records the reporting frontend's odometry at a frame (and at its keyframe, if one is there
  /// and has none yet).
  void ReportFrame(core::Timestamp stamp, const core::SE3& T_odom_body);
  /// Every reported frame by stamp.
  const std::map<core::Timestamp, core::SE3>& Frames() const { return frames_; }

  // --- publication -----------------------------------------------------------------------
  /// The pose the PoseBus shows: the global graph's for a keyframe that left the window, else
  /// the state placed by the window correction (identity until a global solve).
  core::SE3 PublishedPose(std::int64_t id, bool in_window) const;
  /// The keyframe's pose to publish (PublishedPose), with its next revision when it moved since
  /// the last publication (or was never published); nullopt when it did not move and !final.
  /// A move counts when it exceeds `tolerance_m` or `tolerance_rad`.
  std::optional<core::KeyframePose> Publication(std::int64_t id, bool final, bool in_window,
                                                double tolerance_m = 1e-6,
                                                double tolerance_rad = 1e-7);
  /// Records the online global graph's pose of a keyframe that left the window.
  void SetGlobalPose(std::int64_t id, const core::SE3& T_world_body);
  /// The correction of the window's keyframes: T_global_window where the window meets the
  /// solved past.
  void SetWindowCorrection(const core::SE3& T_global_window) { T_global_window_ = T_global_window; }
  /// The correction; nullopt until a global solve set one.
  const std::optional<core::SE3>& window_correction() const { return T_global_window_; }
  /// Forgets the online global estimates (the final solve's result replaces them).
  void ClearGlobalEstimates();

  // --- parameter blocks ------------------------------------------------------------------
  /// Sets a shared block's values (creating it); `constant` blocks are never optimized.
  void SetSharedBlock(BlockKind kind, const std::vector<double>& values, bool constant);
  /// A shared block's values (empty when absent).
  std::vector<double> SharedBlock(BlockKind kind) const;
  /// Adds (or resets) a landmark: its anchor bearing (x/z, y/z) and inverse depth (1/m).
  void SetLandmark(std::int64_t id, const Eigen::Vector3d& bearing_inverse_depth);
  /// Forgets a landmark.
  void RemoveLandmark(std::int64_t id) { landmarks_.erase(id); }
  /// A landmark's [bearing x, bearing y, inverse depth]; nullopt when absent.
  std::optional<Eigen::Vector3d> Landmark(std::int64_t id) const;
  /// The values of a block (nullptr when absent): what a Ceres problem optimizes in place.
  double* Values(const BlockKey& key);
  /// The ambient size of a block (0 when absent).
  int SizeOf(const BlockKey& key) const;
  /// Whether a block lives on the pose manifold (poses; 7-value alignment and extrinsics).
  bool IsPose(const BlockKey& key) const;
  /// Whether a block is held constant.
  bool IsConstant(const BlockKey& key) const;

  // --- the geo-frame ---------------------------------------------------------------------
  /// Sets (or resets) the world-to-geo alignment: its values into the blocks, marked changed.
  void SetGeoAlignment(const frontends::GeoAlignment& alignment);
  /// The alignment with its blocks' current values; nullopt until one was set.
  std::optional<frontends::GeoAlignment> GeoAlignment() const;
  /// The alignment's bookkeeping (nullopt until one was set).
  std::optional<GeoAlignmentState>& alignment() { return alignment_; }
  const std::optional<GeoAlignmentState>& alignment() const { return alignment_; }
  /// The WGS84 origin of the geo-frame.
  void SetGeoOrigin(const core::Geodetic& origin) { geo_origin_ = origin; }
  std::optional<core::Geodetic> geo_origin() const { return geo_origin_; }

  // --- the archive -----------------------------------------------------------------------
  /// Keeps a factor for every global solve.
  void Archive(WindowFactor factor) { archive_.push_back(std::move(factor)); }
  /// Records a factor made for the loop closure of `source` between keyframes a and b
  /// (archived, in the pose graph or in the window), so that WithdrawLoop finds it. The note
  /// keeps the cost alive, so its address names it until the loop is withdrawn.
  void NoteLoopFactor(std::int64_t a, std::int64_t b, const std::string& source,
                      const WindowFactor& factor);
  /// Takes a loop closure out of the archive and the pose graph; returns the costs of every
  /// factor made for it (the window removes its own), empty when no such loop was noted.
  std::vector<std::shared_ptr<ceres::CostFunction>> WithdrawLoop(std::int64_t a, std::int64_t b,
                                                                 const std::string& source);
  /// Keeps a GNSS position for every global solve (bracketed there with the solve's offset).
  void ArchivePosition(const core::PositionConstraint& c) { archive_positions_.push_back(c); }
  const std::vector<WindowFactor>& archive() const { return archive_; }
  const std::vector<core::PositionConstraint>& archive_positions() const {
    return archive_positions_;
  }

  // --- the online pose graph (pose_graph.hpp) ---------------------------------------------
  /// Adds the summary edge from a keyframe that left the window to its successor `to_id`.
  void AddSummaryEdge(WindowFactor edge, std::int64_t to_id);
  /// Adds a factor the summary edges do not carry: a loop closure to a keyframe that had left
  /// the window, or the gauge prior.
  void AddPoseGraphFactor(WindowFactor factor) { pose_graph_.push_back(std::move(factor)); }
  /// Summary edges, loop closures and the gauge prior, in the order they came.
  const std::vector<WindowFactor>& pose_graph() const { return pose_graph_; }
  /// The newest keyframe the summary edges reach; nullopt before the first left the window.
  std::optional<std::int64_t> summarized_until() const { return summarized_until_; }

  // --- global solves ---------------------------------------------------------------------
  /// The keyframes, shared blocks and landmarks for a solve of its own (no archive, frames).
  GraphState CopyForSolve() const;
  /// The keyframes up to `until` and the shared blocks, for a pose-graph solve.
  GraphState CopyPosesForSolve(std::int64_t until) const;
  /// Takes over the keyframe states, shared blocks and landmarks of a solved copy.
  void Commit(const GraphState& solved);

 private:
  struct Entry {
    KeyframeRecord record;
    std::array<double, 7> pose{};
    std::array<double, 9> speed_bias{};
  };
  struct Shared {
    std::vector<double> values;
    bool constant = false;
  };
  Entry& At(std::int64_t id);
  const Entry& At(std::int64_t id) const;

  std::map<std::int64_t, Entry> keyframes_;
  std::map<core::Timestamp, std::int64_t> id_of_stamp_;
  std::int64_t next_id_ = 0;
  std::map<core::Timestamp, core::SE3> frames_;
  std::map<BlockKind, Shared> shared_;
  std::map<std::int64_t, std::array<double, factors::kLandmarkSize>> landmarks_;
  std::optional<GeoAlignmentState> alignment_;
  std::optional<core::Geodetic> geo_origin_;
  std::optional<core::SE3> T_global_window_;
  std::vector<WindowFactor> archive_;
  std::vector<WindowFactor> pose_graph_;
  // The factors made for each loop, by (a, b, source).
  std::map<std::tuple<std::int64_t, std::int64_t, std::string>,
           std::vector<std::shared_ptr<ceres::CostFunction>>>
      loops_;
  std::optional<std::int64_t> summarized_until_;
  std::vector<core::PositionConstraint> archive_positions_;
};

}  // namespace fieldslam::backends
