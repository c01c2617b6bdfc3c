#include "frontends/gnss/gnss_frontend.hpp"

namespace fieldslam::frontends::gnss {

FrontendModule Module() {
  return {"gnss",
          "GNSS fixes: ENU, accuracy weighting, gating, alignment, clock offset",
          {core::SectionSpec::Of<GnssOptions>(
              "gnss", "GNSS frontend: weighting, gating, world-to-geo alignment, clock")},
          [](const FrontendSetup& s) {
            GnssOptions o;
            // The antenna lever arm of the dataset's calibration unless the config sets one.
            if (auto T = s.calibration.BodySensor("gnss0"))
              o.lever_arm_m = {T->translation.x(), T->translation.y(), T->translation.z()};
            s.load_section("gnss", core::VisitOf(o));
            return std::make_unique<GnssFrontend>(o);
          }};
}

}  // namespace fieldslam::frontends::gnss
