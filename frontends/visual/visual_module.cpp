#include "core/error.hpp"
#include "frontends/visual/visual_frontend.hpp"
#include "frontends/visual/visual_options.hpp"

namespace fieldslam::frontends::visual {

FrontendModule Module() {
  return {"visual",
          "stereo ORB odometry as relative poses with PnP information",
          {core::SectionSpec::Of<VisualOdometryOptions>(
               "visual", "visual frontend: rectification, ORB, stereo matching, PnP"),
           core::SectionSpec::Of<VisualFrontendOptions>(
               "visual_frontend",
               "visual measurements in the graph: relative poses or landmarks, information "
               "scale, IMU prediction",
               "visual_backend")},
          [](const FrontendSetup& s) {
            VisualOdometryOptions o;
            s.load_section("visual", core::VisitOf(o));
            VisualFrontendOptions b;
            s.load_section("visual_frontend", core::VisitOf(b));
            if (!s.calibration.stereo)
              throw core::Error(core::ErrorKind::kConfig, core::ErrorLocation{},
                                "estimator.frontends: 'visual' needs a stereo calibration, "
                                "and the dataset has none");
            return std::make_unique<VisualFrontend>(
                *s.calibration.stereo, o, b, s.calibration.BodySensor("cam0").value_or(core::SE3()),
                s.logger);
          }};
}

}  // namespace fieldslam::frontends::visual
