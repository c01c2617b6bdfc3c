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
  void OnKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                  EstimatorContext& ctx) override;
  void OnOptimized(const std::vector<core::NavState>& window, EstimatorContext& ctx) override;
  std::optional<core::NavState> Propagate(const core::NavState& from,
                                          core::Timestamp stamp) const override;
  core::Counters Diagnostics() const override { return counts_; }

 private:
  void TryInitialize(EstimatorContext& ctx);

  ImuOptions options_;
  double init_search_s_;
  std::vector<core::ImuSample> init_samples_;  // before the first keyframe
  std::optional<core::NavState> initial_;
  ImuPreintegrator preintegrator_;
  bool started_ = false;     // the preintegrator runs from the newest keyframe
  bool still_start_ = true;  // the attitude came from a still window
  core::ImuBias bias_;
  core::Counters counts_;
};

/// The imu frontend as a module: name, config sections, factory (registered in
/// frontends/builtin_frontends.cpp).
FrontendModule Module();

}  // namespace fieldslam::frontends::imu
