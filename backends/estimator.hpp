#pragma once
/// The estimator: owns the frontends named in the config, consumes the time-ordered
/// measurement stream, decides keyframes, turns the frontends' measurements for the graph into
/// factors of the sliding window, runs the window and publishes on the PoseBus.
///
/// Per measurement (Feed):
///   1. stamps older than the newest seen are dropped with a warning (the stream is ordered);
///   2. every frontend consumes it (frontends/frontend.hpp) and may propose a keyframe;
///   3. before the first keyframe, the estimator waits until every frontend is ready (IMU:
///      attitude found); then proposals pass the keyframe policy (EstimatorOptions: translation,
///      rotation, time), and with a motion model (IMU) a keyframe is forced after
///      keyframe_max_interval_s so outages of the other sensors are bridged;
///   4. a new keyframe starts at the predicted state in the graph's state (graph_state.hpp, the
///      one owner of every keyframe, shared block, landmark and archived factor); the frontends
///      hand their constraints (core::GraphConstraint), which the factor makers attach
///      (constraint_makers.hpp; GNSS positions are bracketed by the keyframes around their
///      clock-corrected time); the window is solved, moved keyframes published, and the oldest
///      keyframe marginalized (published as final) while the window is over its size.
/// Finish() attaches what is left and, when WindowOptions::final_batch, re-solves every
/// keyframe with every factor at once (the global batch; SuiteSparse through Ceres) and
/// publishes the corrections as new revisions.
///
/// Not thread-safe: feed from one thread. Readers use the PoseBus from any thread.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "backends/backend_options.hpp"
#include "backends/constraint_makers.hpp"
#include "backends/factor_builder.hpp"
#include "backends/global_graph.hpp"
#include "backends/graph_state.hpp"
#include "backends/keyframe_data_router.hpp"
#include "backends/sliding_window.hpp"
#include "backends/variance_components.hpp"
#include "core/counters.hpp"
#include "core/logger.hpp"
#include "core/pose_bus.hpp"
#include "frontends/api/frontend.hpp"

namespace fieldslam::backends {

/// Time spent by one module on one kind of measurement.
struct ModuleTiming {
  std::size_t count = 0;  ///< Calls.
  double total_ms = 0.0;  ///< Sum of wall times, ms.
  double max_ms = 0.0;    ///< Longest call, ms.
  /// Calls per logarithmic bin of their time (bins 2 % wide from 0.1 us): the median without
  /// keeping every call's time (an hour at IMU rate is 720k calls).
  std::vector<std::uint32_t> histogram;

  /// Counts one call of `ms` milliseconds.
  void Add(double ms);
  /// Median time of a call, ms, within 1 % (0 without calls).
  double MedianMs() const;
};

/// Frontends + sliding window + PoseBus.
class Estimator {
 public:
  Estimator(const EstimatorOptions& options, const WindowOptions& window_options,
            std::vector<std::unique_ptr<frontends::Frontend>> frontends,
            core::LoggerPtr logger = core::NullLogger());
  ~Estimator();
  Estimator(const Estimator&) = delete;
  Estimator& operator=(const Estimator&) = delete;

  /// Consumes one measurement of the stream.
  void Feed(const core::Measurement& m);
  /// Ends the stream: attaches pending measurements, runs the final batch, closes the bus.
  void Finish();

  /// Localization-only mode (estimator.mode: localize): hands every frontend the saved map to
  /// register against (Frontend::LoadMap); call before the first Feed. Throws core::Error
  /// kInput (from a frontend: the map lacks what it needs) or kConfig (mode is not localize).
  void LoadMap(const core::LocalizationMap& map);
  /// The frontends' sections of a saved map (Frontend::MapSections), by name; none while
  /// localizing (the loaded map is not grown).
  std::map<std::string, std::string> MapSections() const;
  /// True after LoadMap.
  bool localizing() const { return map_loaded_; }
  /// Where the frontends' keyframe data (deskewed scans) goes, with the keyframe ids (not
  /// owned; it must outlive Feed and Finish); nullptr (the default): frontends hand none.
  void SetKeyframeDataSink(core::KeyframeDataSink* sink) { data_router_.SetSink(sink); }
  /// The bus keyframe poses are published on.
  core::PoseBus& pose_bus() { return bus_; }
  /// Every keyframe, oldest first.
  std::vector<KeyframeRecord> Keyframes() const;
  /// One pose per frame a frontend reported (ReportFramePose), placed on the optimized
  /// keyframes; the keyframes themselves when no frontend reports frames.
  core::Trajectory Trajectory() const;
  /// The world-to-geo alignment estimate, when GNSS aligned the run.
  std::optional<frontends::GeoAlignment> geo_alignment() const { return graph_.GeoAlignment(); }
  /// The WGS84 origin of the geo-frame, when the fixes were geodetic.
  std::optional<core::Geodetic> geo_origin() const { return graph_.geo_origin(); }
  /// Time per module ("imu", "gnss", "backend.solve", ...) and measurement kind.
  const std::map<std::string, std::map<std::string, ModuleTiming>>& timing() const {
    return timing_;
  }
  /// Counters of the frontends and the backend, by module.
  core::ModuleCounters Diagnostics() const;
  /// One frontend's counters (Frontend::Diagnostics); empty for a name that does not run.
  core::Counters FrontendCounters(const std::string& name) const;
  /// Brings the online global graph up to date: waits for the solve in progress (if any),
  /// publishes its revisions now instead of at the next keyframe, and solves once more when a
  /// trigger came meanwhile (tests, benchmarks, an embedding program that wants the corrected
  /// past before it goes on). The sensor-rate path never calls it.
  void WaitForGlobalGraph();
  /// The estimated state at a stamp (see EstimatorContext::PredictState).
  std::optional<core::NavState> PredictState(core::Timestamp stamp) const;
  /// PredictState placed like the published poses (through the online global graph's
  /// correction of the window), so it agrees with the PoseBus.
  std::optional<core::NavState> PredictPublished(core::Timestamp stamp) const;
  /// Covariance of the relative pose between the two newest keyframes after the last window
  /// solve, [dt (m), dphi (rad)] in the older one; nullopt when not computed.
  std::optional<core::Matrix6d> NewestStepCovariance() const;
  /// The newest keyframe's record; nullopt before the first.
  std::optional<KeyframeRecord> NewestKeyframe() const {
    return graph_.empty() ? std::nullopt : std::optional<KeyframeRecord>(graph_.Newest());
  }

 private:
  class Context;
  friend class Context;

  // Feed's keyframe decisions.
  void StartWhenReady(core::Timestamp stamp);
  void CreateProposedKeyframes(core::Timestamp stamp);
  bool AcceptProposal(core::Timestamp stamp) const;
  // CreateKeyframe's steps, in order.
  void CreateKeyframe(core::Timestamp stamp);
  std::int64_t AddKeyframeAt(core::Timestamp stamp);
  void AddGauge(std::int64_t id);
  std::optional<frontends::StartPose> StartPoseOfFrontends() const;  // localizing on a map
  void CollectConstraints(std::optional<core::Timestamp> previous, core::Timestamp stamp);
  std::vector<std::int64_t> AttachConstraints(AttachPhase phase);  // the loops' newer ends
  void SolveWindow(core::Timestamp stamp);
  void MarginalizeBeyondWindow();
  void SummarizeOldest();  // its summary edge, before it leaves the window
  WindowFactor WindowEdge(std::int64_t a, std::int64_t b);  // pose_graph.hpp
  void UpdateGlobalGraph();
  void NotifyOptimized();
  // The online global graph: what triggers a solve, its job, and taking over its result.
  bool GlobalSolveDue() const;
  GlobalSolveJob PrepareGlobalSolve(int max_iterations);  // every archived factor
  GlobalSolveJob PreparePoseGraphSolve();                 // the summarized pose graph
  void AddGnssToJob(GlobalSolveJob& job,
                    const std::vector<std::pair<std::int64_t, core::Timestamp>>& keyframes,
                    bool extrapolate) const;
  void ApplyGlobalResult(const GlobalSolveResult& result);
  // estimator.hold_alignment_after_m: the window holds the GNSS alignment once it has a baseline.
  void HoldAlignmentOnceKnown(core::Timestamp stamp);

  std::optional<core::SE3> FramePose(core::Timestamp stamp) const;
  void Publish(bool all_final);
  bool RunBatch();  // false when the batch was not usable (the window estimates stay)
  // One batch solve with the variance factors applied; committed when usable (nullopt when
  // not). `factors`: the factors it solved, as weighted.
  std::optional<GlobalSolveResult> SolveBatch(std::vector<WindowFactor>* factors);
  // backend.variance_components: re-weights and re-solves the batch from its solution.
  void EstimateVarianceComponents(std::vector<WindowFactor> factors, GraphState state);
  void NoteVarianceComponents(const std::vector<VarianceGroupEstimate>& last, int solves,
                              bool converged);
  // Diagnoses a batch that moved the first keyframe's roll/pitch far from its prior.
  void NoteBatchTilt(std::int64_t first, const Eigen::Quaterniond& before);
  void FinishFrontends();      // Frontend::Finish; late relative poses into the archive
  bool AfterBatchFrontends();  // Frontend::AfterBatch; true when it archived new factors
  void Time(const std::string& module, const std::string& kind, double ms);

  EstimatorOptions options_;
  WindowOptions window_options_;
  std::vector<std::unique_ptr<frontends::Frontend>> frontends_;
  core::LoggerPtr logger_;
  std::unique_ptr<Context> context_;
  GraphState graph_;      // the one owner of the graph's state
  SlidingWindow window_;  // the active subset of graph_
  ConstraintQueue queue_;
  LandmarkBook landmarks_;  // tight visual coupling: which observations make which landmark
  core::PoseBus bus_;
  KeyframeDataRouter data_router_;
  std::string frame_source_;
  std::vector<core::Timestamp> proposals_;
  std::optional<core::Timestamp> newest_stamp_;
  std::optional<core::Timestamp> ready_since_;  // when every frontend became ready
  bool gravity_aligned_ = false;
  bool map_loaded_ = false;  // LoadMap: localizing on a saved map
  std::map<std::string, std::map<std::string, ModuleTiming>> timing_;
  core::Counters counts_;
  VarianceComponents variance_;  // the final batch's factor groups (variance_components.hpp)
  // The online global graph: loops and keyframes since the last solve started, and the
  // alignment's translation then.
  std::vector<std::int64_t> loops_pending_;  // newer ends of loops no online solve has had
  int keyframes_since_global_ = 0;
  std::optional<Eigen::Vector3d> alignment_at_global_;
  GlobalGraph global_;  // last member: its worker is joined before the rest goes
};

}  // namespace fieldslam::backends
