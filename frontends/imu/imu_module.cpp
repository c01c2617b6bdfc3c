#include "frontends/imu/imu_frontend.hpp"

namespace fieldslam::frontends::imu {

FrontendModule Module() {
  return {"imu",
          "IMU preintegration between keyframes, attitude init, propagation",
          {core::SectionSpec::Of<ImuOptions>("imu",
                                             "IMU noise model, preintegration and initialization")},
          [](const FrontendSetup& s) {
            ImuOptions o;
            s.load_section("imu", core::VisitOf(o));
            return std::make_unique<ImuFrontend>(o);
          }};
}

}  // namespace fieldslam::frontends::imu
