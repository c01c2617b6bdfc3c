#include "frontends/imu/imu_frontend.hpp"

#include <algorithm>
#include <limits>

#include "frontends/imu/static_initializer.hpp"

namespace fieldslam::frontends::imu {

ImuFrontend::ImuFrontend(const ImuOptions& options, double init_search_s)
    : options_(options), init_search_s_(init_search_s), preintegrator_(options) {}

void ImuFrontend::Consume(const core::Measurement& m, EstimatorContext& ctx) {
  const auto* sample = std::get_if<core::ImuSample>(&m);
  if (sample == nullptr) return;
  counts_.Add("samples");
  if (started_) {
    const SampleStatus status = preintegrator_.Integrate(*sample);
    if (status == SampleStatus::kSkippedNonFinite ||
        status == SampleStatus::kSkippedNonIncreasing) {
      counts_.Add("skipped");
      ctx.log().Warn(std::string("imu: sample at t=") +
                     std::to_string(static_cast<double>(sample->stamp_ns) * 1e-9) + " s skipped (" +
                     ToString(status) + ")");
    }
    return;
  }
  if (!sample->gyro.allFinite() || !sample->accel.allFinite()) {
    counts_.Add("skipped");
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
  (void)previous;
  preintegrator_.IntegrateTo(stamp);
  core::ImuConstraint c;
  c.preintegrated = preintegrator_.result();
  if (c.preintegrated.num_gaps > 0) counts_.Add("gaps", c.preintegrated.num_gaps);
  ctx.Add(c);
  preintegrator_.Reset(stamp, bias_);
}

void ImuFrontend::OnOptimized(const std::vector<core::NavState>& window, EstimatorContext& ctx) {
  (void)ctx;
  if (window.empty()) return;
  bias_.gyro = window.back().gyro_bias;
  bias_.accel = window.back().accel_bias;
}

std::optional<core::NavState> ImuFrontend::Propagate(const core::NavState& from,
                                                     core::Timestamp stamp) const {
  if (!started_ || from.stamp_ns != preintegrator_.result().start_ns || stamp < from.stamp_ns)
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
