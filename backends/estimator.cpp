#include "backends/estimator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "backends/estimator_impl.hpp"
#include "backends/factor_builder.hpp"
#include "backends/keyframe_policy.hpp"
#include "core/error.hpp"
#include "core/units.hpp"

namespace fieldslam::backends {

namespace {

using Clock = std::chrono::steady_clock;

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
    e_.frames_[stamp] = T_odom_body;
    // A frame reported after its keyframe was made (a LiDAR scan held for its IMU deskew).
    if (auto it = e_.id_of_stamp_.find(stamp); it != e_.id_of_stamp_.end()) {
      KeyframeRecord& kf = e_.history_[it->second];
      if (!kf.T_odom_body) kf.T_odom_body = T_odom_body;
    }
  }
  void AddRelativePose(const core::RelativePoseConstraint& c) override {
    e_.impl_->new_relative.push_back(c);
  }
  void AddPosition(const core::PositionConstraint& c) override {
    e_.impl_->pending_positions.push_back(c);
  }
  void AddImu(const core::ImuConstraint& c) override { e_.impl_->new_imu.push_back(c); }
  void SetStereoCamera(const core::StereoCameraModel& camera) override {
    e_.impl_->landmarks.SetCamera(camera);
  }
  void AddStereoObservation(const core::StereoLandmarkObservation& o) override {
    e_.impl_->new_observations.push_back(o);
  }
  bool WantsKeyframeData() const override { return e_.data_router_.active(); }
  void AttachKeyframeData(core::KeyframeData data) override {
    e_.data_router_.Attach(std::move(data), e_.id_of_stamp_, e_.gravity_aligned_);
  }
  void SetGeoAlignment(const frontends::GeoAlignment& alignment) override {
    e_.alignment_ = alignment;
    e_.impl_->alignment_changed = true;
  }
  std::optional<frontends::GeoAlignment> CurrentGeoAlignment() const override {
    return e_.alignment_;
  }
  void SetGeoOrigin(const core::Geodetic& origin) override { e_.geo_origin_ = origin; }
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
      impl_(std::make_unique<Impl>()),
      window_(window_options) {
  if (frontends_.empty())
    throw core::Error(core::ErrorKind::kConfig, core::ErrorLocation{},
                      "estimator: no frontends to run");
  data_router_.SetPoseLookup([this](std::int64_t id) -> std::optional<core::SE3> {
    const auto it = history_.find(id);
    if (it == history_.end()) return std::nullopt;
    return it->second.state.T_world_body;
  });
}

Estimator::~Estimator() = default;

void Estimator::Time(const std::string& module, const std::string& kind, double ms) {
  ModuleTiming& t = timing_[module][kind];
  t.count += 1;
  t.total_ms += ms;
  t.max_ms = std::max(t.max_ms, ms);
}

void Estimator::Feed(const core::Measurement& m) {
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
  if (history_.empty()) {
    const bool ready = std::all_of(frontends_.begin(), frontends_.end(),
                                   [](const auto& f) { return f->ReadyToStart(); });
    if (ready && !ready_since_) ready_since_ = stamp;
    // With a frontend that reports frames (LiDAR, visual, odometry), the first keyframe waits
    // for one of its proposals (a keyframe at a frame anchors the per-frame outputs), at most
    // keyframe_max_interval_s.
    const bool wait_for_frame =
        !frame_source_.empty() && proposals_.empty() && ready_since_ &&
        stamp - *ready_since_ < core::FromSeconds(options_.keyframe_max_interval_s);
    if (ready && !wait_for_frame) {
      for (const auto& f : frontends_)
        if (f->InitialState()) gravity_aligned_ = true;
      core::Timestamp first = stamp;
      for (core::Timestamp p : proposals_)
        if (p <= stamp) first = std::min(first, p);
      CreateKeyframe(proposals_.empty() ? stamp : first);
    }
  } else {
    bool created = false;
    for (core::Timestamp p : proposals_) {
      if (p > history_.rbegin()->second.state.stamp_ns && AcceptProposal(p)) {
        CreateKeyframe(p);
        created = true;
      }
    }
    const core::Timestamp last_kf = history_.rbegin()->second.state.stamp_ns;
    // With a motion model (IMU) a keyframe is forced when none came for max_interval (twice
    // that when a frame-reporting frontend runs: its next frame is the better keyframe).
    const double force_after = ForcedKeyframeAfterS(options_, !frame_source_.empty());
    if (!created && gravity_aligned_ && stamp - last_kf >= core::FromSeconds(force_after)) {
      counts_.Add("forced_keyframes");
      CreateKeyframe(stamp);
    }
  }
  proposals_.clear();
}

void Estimator::FinishFrontends() {
  // What the frontends still held (a LiDAR scan waiting for its sweep's IMU samples): its
  // frame pose now, its relative poses into the archive of the final batch.
  for (auto& f : frontends_) {
    context_->current_ = f->name();
    f->Finish(*context_);
  }
  ArchiveNewRelative();
}

bool Estimator::AfterBatchFrontends() {
  for (auto& f : frontends_) {
    context_->current_ = f->name();
    f->AfterBatch(*context_);
  }
  return ArchiveNewRelative() > 0;
}

std::size_t Estimator::ArchiveNewRelative() {
  std::size_t archived = 0;
  for (const auto& c : impl_->new_relative) {
    const auto a = id_of_stamp_.find(c.from_ns);
    const auto b = id_of_stamp_.find(c.to_ns);
    if (a == id_of_stamp_.end() || b == id_of_stamp_.end() || a->second == b->second ||
        !c.T_from_to.translation.allFinite() || !c.information.allFinite()) {
      counts_.Add("dropped_constraints");
      continue;
    }
    WindowFactor f = MakeRelativePoseFactor(c, a->second, b->second);
    if (c.loop_closure) f.loss = LoopLossOf(window_options_);
    impl_->archive.push_back(std::move(f));
    ++archived;
  }
  impl_->new_relative.clear();
  return archived;
}

bool Estimator::AcceptProposal(core::Timestamp stamp) const {
  return AcceptKeyframeProposal(options_, history_.rbegin()->second.state, stamp,
                                [this](core::Timestamp t) -> std::optional<core::SE3> {
                                  const auto predicted = PredictState(t);
                                  if (!predicted) return std::nullopt;
                                  return predicted->T_world_body;
                                });
}

std::optional<core::SE3> Estimator::FramePose(core::Timestamp stamp) const {
  if (frames_.empty() || history_.empty()) return std::nullopt;
  // Anchor: the newest keyframe at or before the frame that has an odometry pose. Between two
  // such keyframes the placements from both are blended by time, so the odometry's own drift
  // between keyframes (along a degenerate direction it is the prediction) is spread instead of
  // showing as a jump at the next keyframe (sim canal, LiDAR-inertial + GNSS: per-frame APE
  // 0.95 m against 0.17 m for the keyframes alone with the anchor only).
  const auto place = [this](core::Timestamp t,
                            const core::SE3& T_odom) -> std::optional<core::SE3> {
    auto it = id_of_stamp_.upper_bound(t);
    while (it != id_of_stamp_.begin()) {
      --it;
      const KeyframeRecord& kf = history_.at(it->second);
      if (!kf.T_odom_body) continue;
      const core::SE3 from_lo = kf.state.T_world_body * kf.T_odom_body->Inverse() * T_odom;
      if (it->first == t) return from_lo;
      for (auto next = id_of_stamp_.upper_bound(t); next != id_of_stamp_.end(); ++next) {
        const KeyframeRecord& hi = history_.at(next->second);
        if (!hi.T_odom_body) continue;
        const core::SE3 from_hi = hi.state.T_world_body * hi.T_odom_body->Inverse() * T_odom;
        const double s =
            static_cast<double>(t - it->first) / static_cast<double>(next->first - it->first);
        return core::Interpolate(from_lo, from_hi, s);
      }
      return from_lo;
    }
    for (const auto& [kid, kf] : history_)  // frames before the first anchored keyframe
      if (kf.T_odom_body) return kf.state.T_world_body * kf.T_odom_body->Inverse() * T_odom;
    return std::nullopt;
  };
  auto hi = frames_.lower_bound(stamp);
  if (hi != frames_.end() && hi->first == stamp) return place(stamp, hi->second);
  if (hi == frames_.end()) {
    // Beyond the newest frame: constant velocity from the last two frames.
    auto last = std::prev(frames_.end());
    if (last == frames_.begin()) return place(last->first, last->second);
    auto prev = std::prev(last);
    const auto a = place(prev->first, prev->second);
    const auto b = place(last->first, last->second);
    if (!a || !b) return std::nullopt;
    const double s =
        static_cast<double>(stamp - prev->first) / static_cast<double>(last->first - prev->first);
    return core::Interpolate(*a, *b, s);
  }
  if (hi == frames_.begin()) return std::nullopt;
  auto lo = std::prev(hi);
  const auto a = place(lo->first, lo->second);
  const auto b = place(hi->first, hi->second);
  if (!a || !b) return a ? a : b;
  const double s =
      static_cast<double>(stamp - lo->first) / static_cast<double>(hi->first - lo->first);
  return core::Interpolate(*a, *b, s);
}

std::optional<core::NavState> Estimator::PredictState(core::Timestamp stamp) const {
  if (history_.empty()) return std::nullopt;
  const core::NavState& newest = history_.rbegin()->second.state;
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
  auto hi = std::find_if(history_.begin(), history_.end(),
                         [stamp](const auto& kv) { return kv.second.state.stamp_ns >= stamp; });
  if (hi == history_.begin()) {
    core::NavState s = hi->second.state;
    s.stamp_ns = stamp;
    return s;
  }
  const core::NavState& b = hi->second.state;
  const core::NavState& a = std::prev(hi)->second.state;
  const double s =
      static_cast<double>(stamp - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  core::NavState out = a;
  out.stamp_ns = stamp;
  out.T_world_body = core::Interpolate(a.T_world_body, b.T_world_body, s);
  out.v_world = (1.0 - s) * a.v_world + s * b.v_world;
  return out;
}

void Estimator::CreateKeyframe(core::Timestamp stamp) {
  const bool first = history_.empty();
  std::optional<core::Timestamp> previous;
  core::NavState state;
  if (first) {
    for (const auto& f : frontends_)
      if (auto s = f->InitialState()) state = *s;
  } else {
    previous = history_.rbegin()->second.state.stamp_ns;
    state = PredictState(stamp).value_or(history_.rbegin()->second.state);
  }
  state.stamp_ns = stamp;
  const std::int64_t id = next_id_++;
  KeyframeRecord record;
  record.id = id;
  record.state = state;
  if (auto it = frames_.find(stamp); it != frames_.end()) record.T_odom_body = it->second;
  history_[id] = record;
  id_of_stamp_[stamp] = id;
  data_router_.OnKeyframe(stamp, id, gravity_aligned_);
  window_.AddKeyframe(id, state);

  if (first) {
    // The gauge: position and heading fixed at the first keyframe; with an IMU roll and pitch
    // come from gravity (loosely held), the speed and biases from the initializer.
    const double sp = options_.initial_position_sigma_m;
    const double sy = core::DegToRad(options_.initial_yaw_sigma_deg);
    core::Matrix6d info = core::Matrix6d::Zero();
    info.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() / (sp * sp);
    if (gravity_aligned_) {
      const double st = core::DegToRad(options_.initial_tilt_sigma_deg);
      const Eigen::Vector3d z_body =
          state.T_world_body.rotation.conjugate() * Eigen::Vector3d::UnitZ();
      const Eigen::Matrix3d P = z_body * z_body.transpose();
      info.bottomRightCorner<3, 3>() =
          P / (sy * sy) + (Eigen::Matrix3d::Identity() - P) / (st * st);
    } else {
      info.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() / (sy * sy);
    }
    WindowFactor prior = MakePosePrior(id, state.T_world_body, info);
    window_.AddFactor(prior);
    impl_->archive.push_back(prior);
    if (gravity_aligned_) {
      Eigen::Matrix<double, 9, 1> sigmas;
      double velocity_sigma = options_.initial_velocity_sigma_mps;
      for (const auto& f : frontends_)
        if (f->InitialState()) velocity_sigma = std::max(velocity_sigma, f->InitialVelocitySigma());
      sigmas << Eigen::Vector3d::Constant(velocity_sigma),
          Eigen::Vector3d::Constant(options_.initial_gyro_bias_sigma),
          Eigen::Vector3d::Constant(options_.initial_accel_bias_sigma);
      WindowFactor sb = MakeSpeedBiasPrior(id, state, sigmas);
      window_.AddFactor(sb);
      impl_->archive.push_back(sb);
    }
  }

  for (auto& f : frontends_) {
    context_->current_ = f->name();
    const auto t0 = Clock::now();
    f->OnKeyframe(previous, stamp, *context_);
    Time(f->name(), "keyframe", MsSince(t0));
  }
  const auto id_at = [this](core::Timestamp t) -> std::optional<std::int64_t> {
    auto it = id_of_stamp_.find(t);
    if (it == id_of_stamp_.end()) return std::nullopt;
    return it->second;
  };
  for (const auto& c : impl_->new_relative) {
    const auto a = id_at(c.from_ns);
    const auto b = id_at(c.to_ns);
    if (!a || !b || *a == *b || !c.T_from_to.translation.allFinite() ||
        !c.information.allFinite()) {
      counts_.Add("dropped_constraints");
      logger_->Warn("estimator: " + c.source + " relative pose " + core::FormatSeconds(c.from_ns) +
                    " -> " + core::FormatSeconds(c.to_ns) +
                    " s dropped: not between two keyframes or not finite");
      continue;
    }
    WindowFactor f = MakeRelativePoseFactor(c, *a, *b);
    if (c.loop_closure) f.loss = LoopLossOf(window_options_);
    impl_->archive.push_back(f);
    if (window_.Contains(*a) && window_.Contains(*b)) {
      window_.AddFactor(std::move(f));
    } else if (window_.Contains(*b)) {
      // From a keyframe that left the window (a loop closure): it is held at its estimate.
      WindowFactor anchored =
          MakeAnchoredRelativePoseFactor(c, history_.at(*a).state.T_world_body, *b);
      anchored.loss = f.loss;
      window_.AddFactor(std::move(anchored));
      counts_.Add("anchored_relative_poses");
    } else {
      // Both ends left the window (a closure handed out late): only the final batch has it.
      counts_.Add("relative_poses_batch_only");
      logger_->Debug("estimator: " + c.source + " relative pose " + core::FormatSeconds(c.from_ns) +
                     " -> " + core::FormatSeconds(c.to_ns) +
                     " s: both keyframes left the window; kept for the final batch only");
    }
  }
  for (const auto& c : impl_->new_imu) {
    const auto a = id_at(c.preintegrated.start_ns);
    const auto b = id_at(c.preintegrated.end_ns);
    if (!a || !b || c.preintegrated.dt_s <= 0.0) {
      counts_.Add("dropped_constraints");
      continue;
    }
    WindowFactor f = MakeImuFactor(c, *a, *b);
    impl_->archive.push_back(f);
    if (window_.Contains(*a) && window_.Contains(*b)) window_.AddFactor(std::move(f));
  }
  impl_->landmarks.Attach(impl_->new_observations, id_at, window_, window_options_, counts_);
  impl_->new_relative.clear();
  impl_->new_imu.clear();
  impl_->new_observations.clear();

  AttachPositions(/*final=*/false);

  const auto t0 = Clock::now();
  const SolveReport report = window_.Solve();
  Time("backend", "solve", MsSince(t0));
  counts_.Add("solver_iterations", report.iterations);
  impl_->landmarks.AfterSolve(window_, window_options_, counts_);
  if (!report.usable) {
    counts_.Add("unusable_solves");
    logger_->Warn("backend: window solve at t=" + core::FormatSeconds(stamp) +
                  " s not usable: " + report.message);
  }
  for (const auto& [kid, s] : window_.States()) {
    history_[kid].state = s;
    history_[kid].covariance = window_.Covariance(kid);
  }
  if (alignment_ && impl_->alignment_in_window) {
    alignment_->T_geo_world = AlignmentFromValues(window_.SharedBlock(BlockKind::kAlignment));
    alignment_->time_offset_s = window_.SharedBlock(BlockKind::kTimeOffset).at(0);
    HoldAlignmentOnceKnown(stamp);
  }
  Publish(false);
  while (static_cast<int>(window_.size()) > window_options_.window_size) {
    const auto t1 = Clock::now();
    const std::int64_t oldest = window_.States().front().first;
    window_.MarginalizeOldest();
    Time("backend", "marginalize", MsSince(t1));
    KeyframeRecord& r = history_[oldest];
    core::KeyframePose p;
    p.id = oldest;
    p.stamp_ns = r.state.stamp_ns;
    p.T_world_body = r.state.T_world_body;
    p.revision = std::max(r.revision, 0);
    p.covariance = r.covariance;
    p.final = true;
    bus_.Publish({p});
  }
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
  if (impl_->alignment_held || options_.hold_alignment_after_m <= 0.0 ||
      !alignment_->estimate_alignment || !alignment_->yaw_only || window_.States().empty())
    return;
  const Eigen::Vector3d p = window_.States().back().second.T_world_body.translation;
  if (impl_->alignment_path_last)
    impl_->alignment_path_m += (p - *impl_->alignment_path_last).norm();
  impl_->alignment_path_last = p;
  if (impl_->alignment_path_m < options_.hold_alignment_after_m) return;
  window_.SetSharedBlock(BlockKind::kAlignment, window_.SharedBlock(BlockKind::kAlignment), true);
  impl_->alignment_held = true;
  counts_.Set("alignment_held", 1.0);
  logger_->Info(
      "estimator: GNSS alignment held fixed in the window from t=" + core::FormatSeconds(stamp) +
      " s, after " + std::to_string(static_cast<int>(impl_->alignment_path_m)) +
      " m with it (estimator.hold_alignment_after_m; the final batch still estimates it)");
}

}  // namespace fieldslam::backends
