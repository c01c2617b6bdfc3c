#pragma once
/// The IMU frontend: static (or, failing that, mean-force) attitude initialization, one
/// preintegrated interval per keyframe pair, and IMU propagation as the estimator's motion
/// model. Body = IMU frame; the world is gravity-aligned (z up, gravity (0, 0, -|g|)).
///
/// Initialization looks for a still window (StaticInitializer) over the first
/// `init_search_s` seconds, sliding the window; when none is found it uses the mean specific
/// force of the latest window as gravity (with a warning: the platform was moving, so the
/// tilt is rough and the velocity unknown: its prior is then wide, InitialVelocitySigma).
/// Only a still window at the start of the data counts as a still start (zero velocity): a
/// still-looking window found after motion may be constant velocity, so it gives the tilt and
/// the gyro bias (its mean rate, which in a steady turn also holds the turn rate) with the
/// velocity unknown.
///
/// A gap between samples longer than `max_gap_s` ends the IMU interval there: the keyframes
/// across the gap get the gap motion prior (imu_gap_prior.hpp: constant velocity and attitude
/// with a wide white-noise acceleration and rate, the biases carried with their random walk),
/// so the estimate goes on from the other sensors, and preintegration restarts at the first
/// keyframe at or after the first sample past the gap, from the newest bias estimate (the
/// graph re-estimates velocity and attitude from the other sensors through the wide prior).
/// Before the start, a gap restarts the search for a still window. Samples whose stamps go
/// back are skipped with one warning per run of them (a clock fault is the reader's to repair,
/// io/asl_stamps.hpp; a live feed reaches this).

#include <deque>
#include <map>
#include <optional>

#include "frontends/api/frontend.hpp"
#include "frontends/api/frontend_registry.hpp"
#include "frontends/imu/imu_options.hpp"
#include "frontends/imu/imu_preintegrator.hpp"

namespace fieldslam::frontends::imu {

/// IMU samples -> ImuConstraints between keyframes, attitude init, propagation.
class ImuFrontend final : public Frontend {
 public:
  explicit ImuFrontend(const ImuOptions& options, double init_search_s = 5.0);

  std::string name() const override { return "imu"; }
  void Consume(const core::Measurement& m, EstimatorContext& ctx) override;
  bool ReadyToStart() const override { return initial_.has_value(); }
  std::optional<core::NavState> InitialState() const override { return initial_; }
  double InitialVelocitySigma() const override { return still_start_ ? 0.1 : 20.0; }
  std::optional<double> InitialGyroBiasSigma() const override { return gyro_bias_sigma_; }
  void OnKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                  EstimatorContext& ctx) override;
  void OnOptimized(const std::vector<core::NavState>& window, EstimatorContext& ctx) override;
  std::optional<core::NavState> Propagate(const core::NavState& from,
                                          core::Timestamp stamp) const override;
  core::Counters Diagnostics() const override { return counts_; }

 private:
  void TryInitialize(EstimatorContext& ctx);
  bool AcceptStamp(const core::ImuSample& sample, EstimatorContext& ctx);
  void OnGap(core::Timestamp from, core::Timestamp to, EstimatorContext& ctx);
  void EnterGap(core::Timestamp from, core::Timestamp seen_at, EstimatorContext& ctx);
  core::Timestamp MaxGapNs() const { return core::FromSeconds(options_.max_gap_s); }
  void KeyframeAcrossGap(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                         EstimatorContext& ctx);

  ImuOptions options_;
  double init_search_s_;
  std::vector<core::ImuSample> init_samples_;  // before the first keyframe
  std::optional<core::NavState> initial_;
  ImuPreintegrator preintegrator_;
  bool started_ = false;                   // the preintegrator runs from the newest keyframe
  bool still_start_ = true;                // the attitude came from a still window
  std::optional<double> gyro_bias_sigma_;  // of the still window's mean rate, rad/s
  core::ImuBias bias_;
  core::Counters counts_;
  std::optional<core::Timestamp> last_stamp_;  // newest accepted sample
  int backward_run_ = 0;                       // samples skipped since the stamps went back
  std::optional<core::Timestamp> gap_from_;    // in a gap since this sample (started only)
  std::vector<core::ImuSample> resumed_;       // samples past the gap, for the restart
  std::optional<core::NavState> newest_;       // the window's newest keyframe state
};

/// The imu frontend as a module: name, config sections, factory (registered in
/// frontends/builtin_frontends.cpp).
FrontendModule Module();

}  // namespace fieldslam::frontends::imu
