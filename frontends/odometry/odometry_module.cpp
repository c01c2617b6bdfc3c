#include "frontends/odometry/odometry_frontend.hpp"

namespace fieldslam::frontends::odometry {

FrontendModule Module() {
  return {"odometry",
          "another system's trajectory as relative-pose measurements",
          {core::SectionSpec::Of<OdometryOptions>(
              "odometry", "external odometry as relative poses: noise model")},
          [](const FrontendSetup& s) {
            OdometryOptions o;
            s.load_section("odometry", core::VisitOf(o));
            return std::make_unique<OdometryFrontend>(o);
          }};
}

}  // namespace fieldslam::frontends::odometry
