#include "frontends/imu/imu_frontend.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "frontends/imu/imu_gap_prior.hpp"
#include "frontends/imu/static_initializer.hpp"

namespace fieldslam::frontends::imu {

namespace {

std::string Seconds(core::Timestamp ns) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3f s", core::ToSeconds(ns));
  return buffer;
}

}  // namespace

ImuFrontend::ImuFrontend(const ImuOptions& options, double init_search_s)
    : options_(options), init_search_s_(init_search_s), preintegrator_(options) {}

void ImuFrontend::Consume(const core::Measurement& m, EstimatorContext& ctx) {
  const auto* sample = std::get_if<core::ImuSample>(&m);
  if (sample == nullptr) return;
  counts_.Add("samples");
  if (!sample->gyro.allFinite() || !sample->accel.allFinite()) {
    counts_.Add("skipped");
    if (started_)
      ctx.log().Warn("imu: sample at t=" + core::FormatSeconds(sample->stamp_ns) +
                     " s skipped (non-finite value)");
    return;
  }
  if (!AcceptStamp(*sample, ctx)) return;
  if (started_) {
    if (gap_from_) {
      resumed_.push_back(*sample);
      return;
    }
    if (preintegrator_.Integrate(*sample) == SampleStatus::kGapBridged) counts_.Add("bridged");
    return;
  }
  init_samples_.push_back(*sample);
  if (!initial_) {
    TryInitialize(ctx);
  } else if (init_samples_.size() > 1 &&
             sample->stamp_ns - init_samples_.front().stamp_ns > core::FromSeconds(4.0)) {
    // Initialized, the first keyframe still to come (a map search): only the newest samples
    // can reach its IMU interval.
    const core::Timestamp keep = sample->stamp_ns - core::FromSeconds(2.0);
    init_samples_.erase(
        init_samples_.begin(),
        std::find_if(init_samples_.begin(), init_samples_.end(),
                     [keep](const core::ImuSample& s) { return s.stamp_ns >= keep; }));
  }
}

bool ImuFrontend::AcceptStamp(const core::ImuSample& sample, EstimatorContext& ctx) {
  if (last_stamp_ && sample.stamp_ns <= *last_stamp_) {
    counts_.Add("skipped");
    if (backward_run_++ == 0)
      ctx.log().Warn("imu: sample at t=" + core::FormatSeconds(sample.stamp_ns) +
                     " s is not after the previous one (t=" + core::FormatSeconds(*last_stamp_) +
                     " s): skipped, with the samples after it until the stamps pass t=" +
                     core::FormatSeconds(*last_stamp_) + " s");
    return false;
  }
  if (backward_run_ > 1)
    ctx.log().Warn("imu: " + std::to_string(backward_run_) +
                   " samples with stamps going back were skipped before t=" +
                   core::FormatSeconds(sample.stamp_ns) + " s");
  backward_run_ = 0;
  if (last_stamp_ && sample.stamp_ns - *last_stamp_ > MaxGapNs())
    OnGap(*last_stamp_, sample.stamp_ns, ctx);
  last_stamp_ = sample.stamp_ns;
  return true;
}

void ImuFrontend::OnGap(core::Timestamp from, core::Timestamp to, EstimatorContext& ctx) {
  if (started_) {
    if (!gap_from_) EnterGap(from, to, ctx);
    resumed_.clear();
    return;
  }
  counts_.Add("gaps_ended");
  ctx.log().Warn("imu: no samples from t=" + core::FormatSeconds(from) + " to " +
                 core::FormatSeconds(to) + " s (" + Seconds(to - from) +
                 ", more than imu.max_gap_s): the initialization starts again after it");
  init_samples_.clear();  // a still window must not span the gap
}

void ImuFrontend::EnterGap(core::Timestamp from, core::Timestamp seen_at, EstimatorContext& ctx) {
  counts_.Add("gaps_ended");
  ctx.log().Warn("imu: no samples since t=" + core::FormatSeconds(from) + " s (" +
                 Seconds(seen_at - from) + " at t=" + core::FormatSeconds(seen_at) +
                 " s, more than imu.max_gap_s = " + Seconds(MaxGapNs()) +
                 "): the IMU interval ends there; the keyframes across the gap get a "
                 "constant-velocity prior until preintegration restarts after it");
  gap_from_ = from;
  resumed_.clear();
}

void ImuFrontend::TryInitialize(EstimatorContext& ctx) {
  const core::Timestamp first = init_samples_.front().stamp_ns;
  const core::Timestamp last = init_samples_.back().stamp_ns;
  const auto window_ns = static_cast<core::Timestamp>(options_.static_init_window_s * 1e9);
  if (last - first < window_ns) return;
  // Slide: keep only the latest window.
  std::vector<core::ImuSample> window;
  for (const auto& s : init_samples_)
    if (s.stamp_ns >= last - window_ns) window.push_back(s);
  StaticInitResult r = StaticInitializer(options_).Initialize(window);
  const bool give_up =
      static_cast<double>(last - init_samples_.front().stamp_ns) * 1e-9 >= init_search_s_;
  if (!r.success && give_up) {
    const std::string why = r.reason;
    ImuOptions relaxed = options_;
    relaxed.static_init_max_gyro_std = std::numeric_limits<double>::max();
    relaxed.static_init_max_accel_std = std::numeric_limits<double>::max();
    r = StaticInitializer(relaxed).Initialize(window);
    if (r.success) {
      ctx.log().Warn("imu: no still window in the first " + std::to_string(init_search_s_) +
                     " s (" + why +
                     "); attitude from the mean specific force, gyro bias and velocity zero");
      r.bias = core::ImuBias{};
      still_start_ = false;
    }
  }
  if (!r.success) return;
  // An IMU cannot tell rest from constant velocity: only a still window at the start of the
  // data is a still start (velocity zero). A later one follows motion, so the velocity prior
  // is wide. Its mean rate is kept as the gyro bias: in a straight cruise it is the bias, in a
  // steady turn it also holds the turn rate, which nothing here can separate. Zero biases would
  // be worse where the other sensors barely see yaw (a canal's axis and its coupled yaw).
  if (r.success && still_start_ && window.front().stamp_ns - first > window_ns / 10) {
    ctx.log().Warn("imu: the first still-looking window is at t=" +
                   core::FormatSeconds(window.front().stamp_ns) +
                   " s, after motion: the platform may be moving at constant velocity; "
                   "attitude and gyro bias from it, velocity unknown");
    still_start_ = false;
  }
  core::NavState s;
  s.stamp_ns = r.end_ns;
  s.T_world_body = core::SE3(r.R_world_body, Eigen::Vector3d::Zero());
  s.gyro_bias = r.bias.gyro;
  s.accel_bias = r.bias.accel;
  initial_ = s;
  bias_ = r.bias;
  counts_.Set("static_init", still_start_ ? 1.0 : 0.0);
  // The mean rate of a still window is the bias to its standard error (and the bias's own
  // random walk over the window). Held that tightly, the estimator cannot trade a constant yaw
  // rate for the LiDAR's correlated yaw errors (on the canal a wide prior let a final batch
  // turn the whole flight at a constant rate).
  if (still_start_ && r.num_samples > 1) {
    const double se = r.gyro_std.maxCoeff() / std::sqrt(static_cast<double>(r.num_samples));
    const double walk = options_.gyro_random_walk * std::sqrt(options_.static_init_window_s);
    gyro_bias_sigma_ = std::sqrt(se * se + walk * walk);
  }
}

void ImuFrontend::OnKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                             EstimatorContext& ctx) {
  if (!started_) {
    preintegrator_.Reset(stamp, bias_);
    for (const auto& s : init_samples_) preintegrator_.Integrate(s);
    init_samples_.clear();
    started_ = true;
    return;
  }
  // A keyframe past the newest sample by more than max_gap_s: the gap is under way (its end is
  // not known yet), and holding the last sample over it would be a wrong measurement.
  if (!gap_from_ && last_stamp_ && stamp - *last_stamp_ > MaxGapNs()) {
    EnterGap(*last_stamp_, stamp, ctx);
  }
  if (gap_from_) {
    KeyframeAcrossGap(previous, stamp, ctx);
    return;
  }
  preintegrator_.IntegrateTo(stamp);
  core::ImuConstraint c;
  c.preintegrated = preintegrator_.result();
  if (c.preintegrated.num_gaps > 0) counts_.Add("gaps", c.preintegrated.num_gaps);
  if (c.preintegrated.dt_s > 0.0 && !HasPositiveDefiniteCovariance(c.preintegrated)) {
    // One sample step (two keyframes a sample apart): its covariance misses the spread within
    // the step; adding it keeps the factor's Cholesky factor defined.
    counts_.Add("degenerate_intervals");
    AddWithinStepNoise(c.preintegrated, options_);
  }
  ctx.Add(c);
  preintegrator_.Reset(stamp, bias_);
}

void ImuFrontend::KeyframeAcrossGap(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                                    EstimatorContext& ctx) {
  const core::Timestamp from = previous.value_or(preintegrator_.result().start_ns);
  if (stamp > from) {
    const Eigen::Quaterniond R = newest_    ? newest_->T_world_body.rotation
                                 : initial_ ? initial_->T_world_body.rotation
                                            : Eigen::Quaterniond::Identity();
    core::ImuConstraint c;
    c.preintegrated = GapMotionPrior(from, stamp, R, bias_, options_);
    ctx.Add(c);
    counts_.Add("gap_priors");
  }
  if (resumed_.empty() || stamp < resumed_.front().stamp_ns) return;
  // Samples again: a new interval from this keyframe at the newest bias estimate; the samples
  // before the gap hold nothing for it.
  const core::Timestamp resumed_front = resumed_.front().stamp_ns;
  preintegrator_.Restart(stamp, bias_);
  for (const auto& s : resumed_) preintegrator_.Integrate(s);
  resumed_.clear();
  counts_.Add("restarts");
  counts_.Add("gap_s", core::ToSeconds(resumed_front - *gap_from_));
  ctx.log().Info("imu: samples again from t=" + core::FormatSeconds(resumed_front) +
                 " s; preintegration restarts at the keyframe at t=" + core::FormatSeconds(stamp) +
                 " s");
  gap_from_.reset();
}

void ImuFrontend::OnOptimized(const std::vector<core::NavState>& window, EstimatorContext& ctx) {
  (void)ctx;
  if (window.empty()) return;
  newest_ = window.back();
  bias_.gyro = window.back().gyro_bias;
  bias_.accel = window.back().accel_bias;
}

std::optional<core::NavState> ImuFrontend::Propagate(const core::NavState& from,
                                                     core::Timestamp stamp) const {
  if (!started_ || gap_from_ || from.stamp_ns != preintegrator_.result().start_ns ||
      stamp < from.stamp_ns || (last_stamp_ && stamp - *last_stamp_ > MaxGapNs()))
    return std::nullopt;
  // The interval may already hold samples past `stamp` (a frame asks for the state at the
  // previous frame too): integrate exactly up to it, not to the newest sample.
  const core::PreintegratedImu d = preintegrator_.ResultUntil(stamp);
  const core::ImuBias b{from.gyro_bias, from.accel_bias};
  const Eigen::Quaterniond& R_i = from.T_world_body.rotation;
  const Eigen::Vector3d& g = d.gravity_world;
  const double dt = d.dt_s;
  core::NavState s = from;
  s.stamp_ns = stamp;
  s.T_world_body.rotation = (R_i * d.CorrectedDeltaRotation(b.gyro)).normalized();
  s.v_world = from.v_world + g * dt + R_i * d.CorrectedDeltaVelocity(b);
  s.T_world_body.translation = from.T_world_body.translation + from.v_world * dt +
                               0.5 * g * dt * dt + R_i * d.CorrectedDeltaPosition(b);
  return s;
}

}  // namespace fieldslam::frontends::imu
