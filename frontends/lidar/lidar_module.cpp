#include "core/error.hpp"
#include "frontends/lidar/lidar_frontend.hpp"
#include "frontends/lidar/lidar_odometry.hpp"

namespace fieldslam::frontends::lidar {

namespace {

/// The names a dataset's calibration may give the LiDAR.
core::SE3 BodyLidar(const core::SensorRigCalibration& calibration) {
  for (const char* name : {"velodyne", "lidar0", "lidar", "os1", "ouster"}) {
    if (auto T = calibration.BodySensor(name)) return *T;
  }
  return core::SE3();
}

/// A background closure goes out deliver_after_keyframes keyframes late: at the window's size
/// or beyond, both its keyframes have left the window by then and only the final batch would
/// ever use it.
void CheckAgainstWindow(const LoopClosureOptions& loop, int window_size) {
  if (!loop.enabled || !loop.background || loop.deliver_after_keyframes < window_size) return;
  core::ErrorLocation at;
  at.key = "lidar_frontend.loop_closure.deliver_after_keyframes";
  throw core::Error(core::ErrorKind::kConfig, at,
                    std::to_string(loop.deliver_after_keyframes) +
                        " keyframes must be below backend.window_size (" +
                        std::to_string(window_size) +
                        "): a closure handed out that late reaches only the final batch");
}

}  // namespace

FrontendModule Module() {
  return {"lidar",
          "scan-to-map LiDAR odometry as relative poses with registration information",
          {core::SectionSpec::Of<LidarOdometryOptions>(
               "lidar", "LiDAR frontend: preprocessing, scan-to-map registration"),
           core::SectionSpec::Of<LidarFrontendOptions>(
               "lidar_frontend",
               "LiDAR relative poses in the graph: information, degeneracy, IMU prediction, "
               "loop closure",
               "lidar_backend")},
          [](const FrontendSetup& s) {
            LidarOdometryOptions o;
            s.load_section("lidar", core::VisitOf(o));
            LidarFrontendOptions b;
            s.load_section("lidar_frontend", core::VisitOf(b));
            CheckAgainstWindow(b.loop_closure, s.window_size);
            return std::make_unique<LidarFrontend>(o, b, BodyLidar(s.calibration), s.logger);
          }};
}

}  // namespace fieldslam::frontends::lidar
