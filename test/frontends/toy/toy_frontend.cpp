#include "test/frontends/toy/toy_frontend.hpp"

#include <memory>
#include <variant>

namespace fieldslam::test::toy {

void FixDeltaFrontend::Consume(const core::Measurement& m, frontends::EstimatorContext& ctx) {
  const auto* fix = std::get_if<core::GnssFix>(&m);
  if (fix == nullptr || fix->local || fix->status == core::GnssFix::Status::kNoFix) return;
  const core::Geodetic g{fix->latitude_deg, fix->longitude_deg, fix->altitude_m};
  if (!enu_) enu_.emplace(g);
  positions_[fix->stamp_ns] = enu_->ToEnu(g);
  counts_.Add("fixes");
  if (fixes_++ % options_.keyframe_every_n_fixes == 0) ctx.ProposeKeyframe(fix->stamp_ns);
}

void FixDeltaFrontend::OnKeyframe(std::optional<core::Timestamp> previous, core::Timestamp stamp,
                                  frontends::EstimatorContext& ctx) {
  if (!previous) return;
  const auto from = positions_.find(*previous);
  const auto to = positions_.find(stamp);
  if (from == positions_.end() || to == positions_.end()) return;
  core::RelativePoseConstraint c;
  c.from_ns = *previous;
  c.to_ns = stamp;
  c.T_from_to = core::SE3(Eigen::Quaterniond::Identity(), to->second - from->second);
  c.information = core::Matrix6d::Zero();
  c.information.topLeftCorner<3, 3>() =
      Eigen::Matrix3d::Identity() / (options_.sigma_m * options_.sigma_m);
  c.information.bottomRightCorner<3, 3>() =
      Eigen::Matrix3d::Identity() / (options_.rotation_sigma_rad * options_.rotation_sigma_rad);
  c.source = name();
  ctx.Add(c);
  counts_.Add("relative_poses");
}

frontends::FrontendModule Module() {
  return {"toy_fix_delta",
          "a toy frontend: consecutive GNSS fixes as relative poses",
          {core::SectionSpec::Of<FixDeltaOptions>("toy_fix_delta", "the toy frontend's noise")},
          [](const frontends::FrontendSetup& s) {
            FixDeltaOptions o;
            s.load_section("toy_fix_delta", core::VisitOf(o));
            return std::make_unique<FixDeltaFrontend>(o);
          }};
}

}  // namespace fieldslam::test::toy
