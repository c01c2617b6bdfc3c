#pragma once
/// A toy frontend that lives outside the built-in tree, to show what adding a frontend takes:
/// this folder and one registration line (`registry.Register(toy::Module())`). It turns
/// consecutive GNSS fixes into relative poses between keyframes (the difference of their ENU
/// positions, identity rotation): an odometry with no drift, as noisy as a fix.

#include <map>
#include <optional>

#include "core/config.hpp"
#include "core/counters.hpp"
#include "core/geodesy.hpp"
#include "frontends/api/frontend.hpp"
#include "frontends/api/frontend_registry.hpp"

namespace fieldslam::test::toy {

struct FixDeltaOptions {
  double sigma_m = 0.5;              ///< 1-sigma of one relative translation, m.
  double rotation_sigma_rad = 0.01;  ///< 1-sigma of the identity rotation, rad.
  int keyframe_every_n_fixes = 1;    ///< Proposes a keyframe at every n-th fix.

  void Visit(core::ConfigVisitor& v) {
    v.Field("sigma_m", sigma_m, core::Spec("m", "1-sigma of one relative translation").Min(1e-3));
    v.Field("rotation_sigma_rad", rotation_sigma_rad,
            core::Spec("rad", "1-sigma of the identity rotation").Min(1e-6));
    v.Field("keyframe_every_n_fixes", keyframe_every_n_fixes,
            core::Spec("", "propose a keyframe at every n-th fix").Min(1).Max(1000));
  }
};

class FixDeltaFrontend final : public frontends::Frontend {
 public:
  explicit FixDeltaFrontend(const FixDeltaOptions& options) : options_(options) {}
  std::string name() const override { return "toy_fix_delta"; }
  void Consume(const core::Measurement& m, frontends::EstimatorContext& ctx) override;
  void OnKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                  frontends::EstimatorContext& ctx) override;
  core::Counters Diagnostics() const override { return counts_; }

 private:
  FixDeltaOptions options_;
  std::optional<core::LocalEnuFrame> enu_;
  std::map<core::Timestamp, Eigen::Vector3d> positions_;
  int fixes_ = 0;
  core::Counters counts_;
};

/// Name, config section, factory.
frontends::FrontendModule Module();

}  // namespace fieldslam::test::toy
