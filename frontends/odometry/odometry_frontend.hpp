#pragma once
/// The odometry frontend: another system's trajectory used as a sensor (e.g. a recorded
/// ORB-SLAM or wheel odometry). Consecutive keyframes get the relative pose between the
/// odometry's poses at their stamps, with a noise model that grows with the distance moved:
///   sigma_t = max(translation_sigma_min_m, translation_sigma_fraction * d),
///   sigma_r = max(rotation_sigma_min_deg, rotation_sigma_deg_per_m * d),
/// d = the translation between the two poses (m). Every pose is proposed as a keyframe and
/// reported as a frame (one output pose per input pose).

#include <map>

#include "core/config.hpp"
#include "frontends/api/frontend.hpp"
#include "frontends/api/frontend_registry.hpp"

namespace fieldslam::frontends::odometry {

/// Noise model of the external odometry (`odometry:` section).
struct OdometryOptions {
  double translation_sigma_fraction = 0.01;  ///< Per metre travelled, m/m.
  double translation_sigma_min_m = 0.01;     ///< Floor, m.
  double rotation_sigma_deg_per_m = 0.01;    ///< Per metre travelled, deg/m.
  double rotation_sigma_min_deg = 0.05;      ///< Floor, deg.

  void Visit(core::ConfigVisitor& v) {
    v.Field("translation_sigma_fraction", translation_sigma_fraction,
            core::Spec("m/m", "relative-translation 1-sigma per metre travelled").Min(0.0));
    v.Field("translation_sigma_min_m", translation_sigma_min_m,
            core::Spec("m", "floor of the relative-translation 1-sigma").Min(1e-6));
    v.Field("rotation_sigma_deg_per_m", rotation_sigma_deg_per_m,
            core::Spec("deg/m", "relative-rotation 1-sigma per metre travelled").Min(0.0));
    v.Field("rotation_sigma_min_deg", rotation_sigma_min_deg,
            core::Spec("deg", "floor of the relative-rotation 1-sigma").Min(1e-6));
  }
};

/// External odometry poses -> relative-pose constraints between keyframes.
class OdometryFrontend final : public Frontend {
 public:
  explicit OdometryFrontend(const OdometryOptions& options) : options_(options) {}

  std::string name() const override { return "odometry"; }
  void Consume(const core::Measurement& m, EstimatorContext& ctx) override;
  void OnKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                  EstimatorContext& ctx) override;
  core::Counters Diagnostics() const override { return counts_; }

 private:
  std::optional<core::SE3> PoseAt(core::Timestamp stamp) const;

  OdometryOptions options_;
  std::map<core::Timestamp, core::SE3> poses_;  // T_odom_body by stamp, pruned at keyframes
  core::Counters counts_;
};

/// The odometry frontend as a module: name, config sections, factory (registered in
/// frontends/builtin_frontends.cpp).
FrontendModule Module();

}  // namespace fieldslam::frontends::odometry
