#include "backends/estimator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "backends/factor_builder.hpp"
#include "backends/keyframe_policy.hpp"
#include "backends/pose_graph.hpp"
#include "core/error.hpp"
#include "core/units.hpp"
#include "factors/parameter_layout.hpp"

namespace fieldslam::backends {

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kUnknownVelocitySigma = 10.0;  // m/s: a start whose speed nobody knows

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

class Estimator::Context final : public frontends::EstimatorContext {
 public:
  explicit Context(Estimator& e) : e_(e) {}
  std::optional<core::NavState> PredictState(core::Timestamp stamp) const override {
    return e_.PredictState(stamp);
  }
  bool GravityAligned() const override { return e_.gravity_aligned_; }
  void ProposeKeyframe(core::Timestamp stamp) override { e_.proposals_.push_back(stamp); }
  void ReportFramePose(core::Timestamp stamp, const core::SE3& T_odom_body) override {
    if (e_.frame_source_.empty()) e_.frame_source_ = current_;
    if (e_.frame_source_ != current_) return;
    e_.graph_.ReportFrame(stamp, T_odom_body);
  }
  void Add(const core::GraphConstraint& c) override { e_.queue_.Push(c); }
  bool WantsKeyframeData() const override { return e_.data_router_.active(); }
  void AttachKeyframeData(core::KeyframeData data) override {
    e_.data_router_.Attach(std::move(data), e_.graph_.IdsByStamp(), e_.gravity_aligned_);
  }
  void SetGeoAlignment(const frontends::GeoAlignment& alignment) override {
    e_.graph_.SetGeoAlignment(alignment);
  }
  std::optional<frontends::GeoAlignment> CurrentGeoAlignment() const override {
    return e_.graph_.GeoAlignment();
  }
  void SetGeoOrigin(const core::Geodetic& origin) override { e_.graph_.SetGeoOrigin(origin); }
  core::Logger& log() override { return *e_.logger_; }
  std::string current_;  // name of the frontend being called

 private:
  Estimator& e_;
};

Estimator::Estimator(const EstimatorOptions& options, const WindowOptions& window_options,
                     std::vector<std::unique_ptr<frontends::Frontend>> frontends,
                     core::LoggerPtr logger)
    : options_(options),
      window_options_(window_options),
      frontends_(std::move(frontends)),
      logger_(std::move(logger)),
      context_(std::make_unique<Context>(*this)),
      window_(window_options, graph_) {
  if (frontends_.empty())
    throw core::Error(core::ErrorKind::kConfig, core::ErrorLocation{},
                      "estimator: no frontends to run");
  data_router_.SetPoseLookup([this](std::int64_t id) -> std::optional<core::SE3> {
    if (!graph_.HasKeyframe(id)) return std::nullopt;
    return graph_.Keyframe(id).state.T_world_body;
  });
}

Estimator::~Estimator() = default;

void Estimator::Time(const std::string& module, const std::string& kind, double ms) {
  timing_[module][kind].Add(ms);
}

void Estimator::Feed(const core::Measurement& m) {
  if (options_.mode == "localize" && !map_loaded_)
    throw core::Error(core::ErrorKind::kConfig, core::ErrorLocation{},
                      "estimator.mode is localize but no map was loaded (estimator.map)");
  const core::Timestamp stamp = core::StampOf(m);
  if (newest_stamp_ &&
      stamp < *newest_stamp_ - core::FromSeconds(options_.max_stamp_regression_s)) {
    counts_.Add("dropped_out_of_order");
    logger_->Warn(std::string("estimator: ") + core::KindOf(m) + " measurement at t=" +
                  core::FormatSeconds(stamp) + " s dropped: older than the newest stamp t=" +
                  core::FormatSeconds(*newest_stamp_) + " s");
    return;
  }
  newest_stamp_ = newest_stamp_ ? std::max(*newest_stamp_, stamp) : stamp;
  const std::string kind = core::KindOf(m);
  for (auto& f : frontends_) {
    context_->current_ = f->name();
    const auto t0 = Clock::now();
    f->Consume(m, *context_);
    Time(f->name(), kind, MsSince(t0));
  }
  std::sort(proposals_.begin(), proposals_.end());
  if (graph_.empty())
    StartWhenReady(stamp);
  else
    CreateProposedKeyframes(stamp);
  proposals_.clear();
}

void Estimator::StartWhenReady(core::Timestamp stamp) {
  const bool ready = std::all_of(frontends_.begin(), frontends_.end(),
                                 [](const auto& f) { return f->ReadyToStart(); });
  if (ready && !ready_since_) ready_since_ = stamp;
  // With a frontend that reports frames (LiDAR, visual, odometry), the first keyframe waits
  // for one of its proposals (a keyframe at a frame anchors the per-frame outputs), at most
  // keyframe_max_interval_s.
  const bool wait_for_frame =
      !frame_source_.empty() && proposals_.empty() && ready_since_ &&
      stamp - *ready_since_ < core::FromSeconds(options_.keyframe_max_interval_s);
  if (!ready || wait_for_frame) return;
  for (const auto& f : frontends_)
    if (f->InitialState()) gravity_aligned_ = true;
  core::Timestamp first = stamp;
  for (core::Timestamp p : proposals_)
    if (p <= stamp) first = std::min(first, p);
  CreateKeyframe(proposals_.empty() ? stamp : first);
}

void Estimator::CreateProposedKeyframes(core::Timestamp stamp) {
  bool created = false;
  for (core::Timestamp p : proposals_) {
    if (p > graph_.Newest().state.stamp_ns && AcceptProposal(p)) {
      CreateKeyframe(p);
      created = true;
    }
  }
  const core::Timestamp last_kf = graph_.Newest().state.stamp_ns;
  // With a motion model (IMU) a keyframe is forced when none came for max_interval (twice
  // that when a frame-reporting frontend runs: its next frame is the better keyframe).
  const double force_after = ForcedKeyframeAfterS(options_, !frame_source_.empty());
  if (!created && gravity_aligned_ && stamp - last_kf >= core::FromSeconds(force_after)) {
    counts_.Add("forced_keyframes");
    CreateKeyframe(stamp);
  }
}

void Estimator::FinishFrontends() {
  // What the frontends still held (a LiDAR scan waiting for its sweep's IMU samples): its
  // frame pose now, its relative poses into the archive of the final batch.
  for (auto& f : frontends_) {
    context_->current_ = f->name();
    f->Finish(*context_);
  }
}

bool Estimator::AfterBatchFrontends() {
  for (auto& f : frontends_) {
    context_->current_ = f->name();
    f->AfterBatch(*context_);
  }
  MakerContext ctx{graph_,          window_, landmarks_, options_,
                   window_options_, counts_, *logger_,   AttachPhase::kArchive};
  queue_.AttachAll(ctx);
  return ctx.archived > 0;
}

std::vector<std::int64_t> Estimator::AttachConstraints(AttachPhase phase) {
  MakerContext ctx{graph_,          window_, landmarks_, options_,
                   window_options_, counts_, *logger_,   phase};
  queue_.AttachAll(ctx);
  return ctx.loop_ends;
}

bool Estimator::AcceptProposal(core::Timestamp stamp) const {
  return AcceptKeyframeProposal(options_, graph_.Newest().state, stamp,
                                [this](core::Timestamp t) -> std::optional<core::SE3> {
                                  const auto predicted = PredictState(t);
                                  if (!predicted) return std::nullopt;
                                  return predicted->T_world_body;
                                });
}

std::optional<core::SE3> Estimator::FramePose(core::Timestamp stamp) const {
  const auto& frames = graph_.Frames();
  const auto& ids = graph_.IdsByStamp();
  if (frames.empty() || graph_.empty()) return std::nullopt;
  // Anchor: the newest keyframe at or before the frame that has an odometry pose. Between two
  // such keyframes the placements from both are blended by time, so the odometry's own drift
  // between keyframes (along a degenerate direction it is the prediction) is spread instead of
  // showing as a jump at the next keyframe (sim canal, LiDAR-inertial + GNSS: per-frame APE
  // 0.95 m against 0.17 m for the keyframes alone with the anchor only).
  const auto place = [this, &ids](core::Timestamp t,
                                  const core::SE3& T_odom) -> std::optional<core::SE3> {
    auto it = ids.upper_bound(t);
    while (it != ids.begin()) {
      --it;
      const KeyframeRecord& kf = graph_.Keyframe(it->second);
      if (!kf.T_odom_body) continue;
      const core::SE3 from_lo = kf.state.T_world_body * kf.T_odom_body->Inverse() * T_odom;
      if (it->first == t) return from_lo;
      for (auto next = ids.upper_bound(t); next != ids.end(); ++next) {
        const KeyframeRecord& hi = graph_.Keyframe(next->second);
        if (!hi.T_odom_body) continue;
        const core::SE3 from_hi = hi.state.T_world_body * hi.T_odom_body->Inverse() * T_odom;
        const double s =
            static_cast<double>(t - it->first) / static_cast<double>(next->first - it->first);
        return core::Interpolate(from_lo, from_hi, s);
      }
      return from_lo;
    }
    for (const auto& [kstamp, kid] : ids) {  // frames before the first anchored keyframe
      const KeyframeRecord& kf = graph_.Keyframe(kid);
      if (kf.T_odom_body) return kf.state.T_world_body * kf.T_odom_body->Inverse() * T_odom;
    }
    return std::nullopt;
  };
  auto hi = frames.lower_bound(stamp);
  if (hi != frames.end() && hi->first == stamp) return place(stamp, hi->second);
  if (hi == frames.end()) {
    // Beyond the newest frame: constant velocity from the last two frames.
    auto last = std::prev(frames.end());
    if (last == frames.begin()) return place(last->first, last->second);
    auto prev = std::prev(last);
    const auto a = place(prev->first, prev->second);
    const auto b = place(last->first, last->second);
    if (!a || !b) return std::nullopt;
    const double s =
        static_cast<double>(stamp - prev->first) / static_cast<double>(last->first - prev->first);
    return core::Interpolate(*a, *b, s);
  }
  if (hi == frames.begin()) return std::nullopt;
  auto lo = std::prev(hi);
  const auto a = place(lo->first, lo->second);
  const auto b = place(hi->first, hi->second);
  if (!a || !b) return a ? a : b;
  const double s =
      static_cast<double>(stamp - lo->first) / static_cast<double>(hi->first - lo->first);
  return core::Interpolate(*a, *b, s);
}

std::optional<core::Matrix6d> Estimator::NewestStepCovariance() const {
  const auto states = window_.States();
  if (states.size() < 2) return std::nullopt;
  const std::int64_t a = states[states.size() - 2].first, b = states.back().first;
  const auto* joint = window_.PairCovariance(a);
  if (!joint) return std::nullopt;
  double pa[7], pb[7];
  factors::PackPose(graph_.Keyframe(a).state.T_world_body, pa);
  factors::PackPose(graph_.Keyframe(b).state.T_world_body, pb);
  return RelativePoseCovariance(pa, pb, *joint);
}

std::optional<core::NavState> Estimator::PredictPublished(core::Timestamp stamp) const {
  std::optional<core::NavState> s = PredictState(stamp);
  const std::optional<core::SE3>& correction = graph_.window_correction();
  if (!s || !correction) return s;
  s->T_world_body = *correction * s->T_world_body;
  s->v_world = correction->rotation * s->v_world;
  return s;
}

std::optional<core::NavState> Estimator::PredictState(core::Timestamp stamp) const {
  if (graph_.empty()) return std::nullopt;
  const core::NavState& newest = graph_.Newest().state;
  if (stamp >= newest.stamp_ns) {
    for (const auto& f : frontends_)
      if (auto s = f->Propagate(newest, stamp)) return s;
  }
  if (const auto T = FramePose(stamp)) {
    core::NavState s = newest;
    s.stamp_ns = stamp;
    s.T_world_body = *T;
    return s;
  }
  if (stamp >= newest.stamp_ns) {
    core::NavState s = newest;
    s.T_world_body.translation +=
        newest.v_world * static_cast<double>(stamp - newest.stamp_ns) * 1e-9;
    s.stamp_ns = stamp;
    return s;
  }
  // Between keyframes: interpolate.
  const auto& ids = graph_.IdsByStamp();
  const auto hi = ids.lower_bound(stamp);
  if (hi == ids.begin()) {
    core::NavState s = graph_.Keyframe(hi->second).state;
    s.stamp_ns = stamp;
    return s;
  }
  const core::NavState& b = graph_.Keyframe(hi->second).state;
  const core::NavState& a = graph_.Keyframe(std::prev(hi)->second).state;
  const double s =
      static_cast<double>(stamp - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  core::NavState out = a;
  out.stamp_ns = stamp;
  out.T_world_body = core::Interpolate(a.T_world_body, b.T_world_body, s);
  out.v_world = (1.0 - s) * a.v_world + s * b.v_world;
  return out;
}

void Estimator::CreateKeyframe(core::Timestamp stamp) {
  const std::optional<core::Timestamp> previous =
      graph_.empty() ? std::nullopt
                     : std::optional<core::Timestamp>(graph_.Newest().state.stamp_ns);
  const std::int64_t id = AddKeyframeAt(stamp);
  if (!previous) AddGauge(id);
  CollectConstraints(previous, stamp);
  for (std::int64_t end : AttachConstraints(AttachPhase::kKeyframe)) loops_pending_.push_back(end);
  SolveWindow(stamp);
  Publish(false);
  MarginalizeBeyondWindow();
  UpdateGlobalGraph();
  NotifyOptimized();
}

std::int64_t Estimator::AddKeyframeAt(core::Timestamp stamp) {
  // The first keyframe starts at the state a frontend knows (IMU: attitude, biases), the others
  // at the prediction.
  core::NavState state;
  if (graph_.empty()) {
    for (const auto& f : frontends_)
      if (auto s = f->InitialState()) state = *s;
    if (const auto start = StartPoseOfFrontends()) state.T_world_body = start->T_world_body;
  } else {
    state = PredictState(stamp).value_or(graph_.Newest().state);
  }
  state.stamp_ns = stamp;
  const std::int64_t id = graph_.AddKeyframe(state);
  data_router_.OnKeyframe(stamp, id, gravity_aligned_);
  window_.AddKeyframe(id, state);
  return id;
}

void Estimator::AddGauge(std::int64_t id) {
  // The gauge: position and heading fixed at the first keyframe; with an IMU roll and pitch
  // come from gravity (loosely held), the speed and biases from the initializer.
  const core::NavState state = graph_.Keyframe(id).state;
  const double sp = options_.initial_position_sigma_m;
  const double sy = core::DegToRad(options_.initial_yaw_sigma_deg);
  core::Matrix6d info = core::Matrix6d::Zero();
  info.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() / (sp * sp);
  if (const auto start = StartPoseOfFrontends()) {
    // Localizing on a saved map: the map's world is the gauge, the start only a loose prior.
    info.topLeftCorner<3, 3>() =
        Eigen::Matrix3d::Identity() / (start->position_sigma_m * start->position_sigma_m);
    info.bottomRightCorner<3, 3>() =
        Eigen::Matrix3d::Identity() / (start->rotation_sigma_rad * start->rotation_sigma_rad);
  } else if (gravity_aligned_) {
    const double st = core::DegToRad(options_.initial_tilt_sigma_deg);
    const Eigen::Vector3d z_body =
        state.T_world_body.rotation.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Matrix3d P = z_body * z_body.transpose();
    info.bottomRightCorner<3, 3>() = P / (sy * sy) + (Eigen::Matrix3d::Identity() - P) / (st * st);
  } else {
    info.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() / (sy * sy);
  }
  WindowFactor prior = MakePosePrior(id, state.T_world_body, info);
  window_.AddFactor(prior);
  graph_.Archive(prior);
  graph_.AddPoseGraphFactor(prior);
  if (!gravity_aligned_) return;
  double velocity_sigma = options_.initial_velocity_sigma_mps;
  double gyro_bias_sigma = options_.initial_gyro_bias_sigma;
  for (const auto& f : frontends_) {
    if (!f->InitialState()) continue;
    velocity_sigma = std::max(velocity_sigma, f->InitialVelocitySigma());
    const auto still_sigma = f->InitialGyroBiasSigma();
    if (options_.gyro_bias_sigma_from_still_start && still_sigma)
      gyro_bias_sigma = std::min(gyro_bias_sigma, *still_sigma);
    // Localizing, the start can come long after the IMU's still window (the map search, a
    // GNSS fix awaited): the body may be moving by then.
    constexpr double kStillFor = 2.0;  // s
    if (StartPoseOfFrontends() &&
        core::ToSeconds(state.stamp_ns - f->InitialState()->stamp_ns) > kStillFor)
      velocity_sigma = std::max(velocity_sigma, kUnknownVelocitySigma);
  }
  Eigen::Matrix<double, 9, 1> sigmas;
  sigmas << Eigen::Vector3d::Constant(velocity_sigma), Eigen::Vector3d::Constant(gyro_bias_sigma),
      Eigen::Vector3d::Constant(options_.initial_accel_bias_sigma);
  WindowFactor sb = MakeSpeedBiasPrior(id, state, sigmas);
  window_.AddFactor(sb);
  graph_.Archive(sb);
}

void Estimator::CollectConstraints(std::optional<core::Timestamp> previous, core::Timestamp stamp) {
  for (auto& f : frontends_) {
    context_->current_ = f->name();
    const auto t0 = Clock::now();
    f->OnKeyframe(previous, stamp, *context_);
    Time(f->name(), "keyframe", MsSince(t0));
  }
}

void Estimator::SolveWindow(core::Timestamp stamp) {
  const auto t0 = Clock::now();
  const SolveReport report = window_.Solve();
  Time("backend", "solve", MsSince(t0));
  counts_.Add("solver_iterations", report.iterations);
  landmarks_.AfterSolve(window_, window_options_, counts_);
  if (!report.usable) {
    counts_.Add("unusable_solves");
    logger_->Warn("backend: window solve at t=" + core::FormatSeconds(stamp) +
                  " s not usable: " + report.message);
  }
  if (graph_.alignment() && graph_.alignment()->in_window) HoldAlignmentOnceKnown(stamp);
}

WindowFactor Estimator::WindowEdge(std::int64_t a, std::int64_t b) {
  // The window's relative pose a -> b with the information of their joint marginal.
  if (const auto* joint = window_.PairCovariance(a))
    if (auto edge = SummarizeRelativePose(a, graph_.Values({BlockKind::kPose, a}), b,
                                          graph_.Values({BlockKind::kPose, b}), *joint))
      return std::move(*edge);
  const GlobalGraphOptions& o = window_options_.global_graph;
  return FixedRelativePose(a, graph_.Keyframe(a).state.T_world_body, b,
                           graph_.Keyframe(b).state.T_world_body, o.edge_sigma_m,
                           core::DegToRad(o.edge_sigma_deg));
}

void Estimator::SummarizeOldest() {
  // The oldest keyframe's edge to its successor in the online pose graph (pose_graph.hpp).
  const auto states = window_.States();
  if (states.size() < 2 || !window_options_.global_graph.online) return;
  if (!window_.PairCovariance(states[0].first)) counts_.Add("summary_edges_without_covariance");
  graph_.AddSummaryEdge(WindowEdge(states[0].first, states[1].first), states[1].first);
}

void Estimator::MarginalizeBeyondWindow() {
  while (static_cast<int>(window_.size()) > window_options_.window_size) {
    const auto t0 = Clock::now();
    const std::int64_t oldest = window_.States().front().first;
    SummarizeOldest();
    window_.MarginalizeOldest();
    Time("backend", "marginalize", MsSince(t0));
    const KeyframeRecord& r = graph_.Keyframe(oldest);
    core::KeyframePose p;
    p.id = oldest;
    p.stamp_ns = r.state.stamp_ns;
    p.T_world_body = graph_.PublishedPose(oldest, false);
    p.revision = std::max(r.revision, 0);
    p.covariance = r.covariance;
    p.final = true;
    bus_.Publish({p});
  }
}

void Estimator::NotifyOptimized() {
  std::vector<core::NavState> states;
  for (const auto& [kid, s] : window_.States()) states.push_back(s);
  for (auto& f : frontends_) {
    context_->current_ = f->name();
    f->OnOptimized(states, *context_);
  }
}

void Estimator::HoldAlignmentOnceKnown(core::Timestamp stamp) {
  // The world's heading and the alignment's yaw are one gauge with GNSS: the GNSS factors fix
  // only their sum. In the window the sum is held, but the split drifts (the marginalization
  // priors are linearized at old values), and the online world-frame trajectory turned with it:
  // 1.7 deg over the demo's flight, 0.61 m APE against 0.083 m after the batch. Once the
  // alignment has a baseline, the window keeps it and the keyframes follow the fixes. Only a
  // yaw-only alignment (an IMU gives gravity): a full rotation from a short, nearly straight
  // stretch leaves the roll about it open.
  GeoAlignmentState& a = *graph_.alignment();
  if (a.held || options_.hold_alignment_after_m <= 0.0 || !a.settings.estimate_alignment ||
      !a.settings.yaw_only || window_.States().empty())
    return;
  const Eigen::Vector3d p = window_.States().back().second.T_world_body.translation;
  if (a.path_last) a.path_m += (p - *a.path_last).norm();
  a.path_last = p;
  if (a.path_m < options_.hold_alignment_after_m) return;
  window_.SetSharedBlock(BlockKind::kAlignment, window_.SharedBlock(BlockKind::kAlignment), true);
  a.held = true;
  counts_.Set("alignment_held", 1.0);
  logger_->Info(
      "estimator: GNSS alignment held fixed in the window from t=" + core::FormatSeconds(stamp) +
      " s, after " + std::to_string(static_cast<int>(a.path_m)) +
      " m with it (estimator.hold_alignment_after_m; the final batch still estimates it)");
}

}  // namespace fieldslam::backends
