// The built-in frontends: one line per frontend folder.
#include "frontends/builtin_frontends.hpp"

#include "frontends/gnss/gnss_frontend.hpp"
#include "frontends/imu/imu_frontend.hpp"
#include "frontends/lidar/lidar_frontend.hpp"
#include "frontends/odometry/odometry_frontend.hpp"
#include "frontends/visual/visual_frontend.hpp"

namespace fieldslam::frontends {

FrontendRegistry DefaultFrontendRegistry() {
  FrontendRegistry r;
  r.Register(imu::Module());
  r.Register(gnss::Module());
  r.Register(odometry::Module());
  r.Register(lidar::Module());
  r.Register(visual::Module());
  return r;
}

}  // namespace fieldslam::frontends
