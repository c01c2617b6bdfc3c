#pragma once
/// The built-in frontends (target fieldslam::frontends, which links every frontend folder).

#include "frontends/api/frontend_registry.hpp"

namespace fieldslam::frontends {

/// imu, gnss, odometry, lidar, visual.
FrontendRegistry DefaultFrontendRegistry();

}  // namespace fieldslam::frontends
