#include "backends/frontend_registry.hpp"

#include <set>

#include "backends/backend_options.hpp"
#include "core/error.hpp"
#include "frontends/gnss/gnss_frontend.hpp"
#include "frontends/imu/imu_frontend.hpp"
#include "frontends/lidar/lidar_frontend.hpp"
#include "frontends/odometry/odometry_frontend.hpp"
#include "frontends/visual/visual_frontend.hpp"

namespace fieldslam::backends {

void FrontendRegistry::Register(const std::string& name, const std::string& doc,
                                FrontendFactory factory) {
  entries_[name] = Entry{doc, std::move(factory)};
}

std::unique_ptr<frontends::Frontend> FrontendRegistry::Create(const std::string& name,
                                                              const FrontendSetup& setup) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) {
    std::string known;
    for (const auto& [n, e] : entries_) known += (known.empty() ? "" : ", ") + n;
    throw core::Error(
        core::ErrorKind::kConfig, core::ErrorLocation{},
        "estimator.frontends: unknown frontend '" + name + "' (known: " + known + ")");
  }
  return it->second.factory(setup);
}

std::vector<std::unique_ptr<frontends::Frontend>> FrontendRegistry::CreateAll(
    const std::vector<std::string>& names, const FrontendSetup& setup) const {
  std::vector<std::unique_ptr<frontends::Frontend>> out;
  std::set<std::string> seen;
  for (const auto& n : names) {
    if (!seen.insert(n).second)
      throw core::Error(core::ErrorKind::kConfig, core::ErrorLocation{},
                        "estimator.frontends: '" + n + "' is listed twice");
    out.push_back(Create(n, setup));
  }
  return out;
}

std::map<std::string, std::string> FrontendRegistry::Names() const {
  std::map<std::string, std::string> out;
  for (const auto& [n, e] : entries_) out[n] = e.doc;
  return out;
}

FrontendRegistry DefaultFrontendRegistry() {
  FrontendRegistry r;
  r.Register("imu", "IMU preintegration between keyframes, attitude init, propagation",
             [](const FrontendSetup& s) {
               frontends::imu::ImuOptions o;
               s.load_section("imu", core::VisitOf(o));
               return std::make_unique<frontends::imu::ImuFrontend>(o);
             });
  r.Register("gnss", "GNSS fixes: ENU, accuracy weighting, gating, alignment, clock offset",
             [](const FrontendSetup& s) {
               frontends::gnss::GnssOptions o;
               // The antenna lever arm of the dataset's calibration unless the config sets one.
               if (auto T = s.calibration.BodySensor("gnss0"))
                 o.lever_arm_m = {T->translation.x(), T->translation.y(), T->translation.z()};
               s.load_section("gnss", core::VisitOf(o));
               return std::make_unique<frontends::gnss::GnssFrontend>(o);
             });
  r.Register("odometry", "another system's trajectory as relative-pose measurements",
             [](const FrontendSetup& s) {
               frontends::odometry::OdometryOptions o;
               s.load_section("odometry", core::VisitOf(o));
               return std::make_unique<frontends::odometry::OdometryFrontend>(o);
             });
  r.Register("lidar", "scan-to-map LiDAR odometry as relative poses with registration information",
             [](const FrontendSetup& s) {
               frontends::lidar::LidarOdometryOptions o;
               s.load_section("lidar", core::VisitOf(o));
               frontends::lidar::LidarFrontendOptions b;
               s.load_section("lidar_backend", core::VisitOf(b));
               // A background closure goes out deliver_after_keyframes keyframes late: at the
               // window's size or beyond, both its keyframes have left the window by then and
               // only the final batch would ever use it.
               WindowOptions window;
               s.load_section("backend", core::VisitOf(window));
               const frontends::lidar::LoopClosureOptions& loop = b.loop_closure;
               if (loop.enabled && loop.background &&
                   loop.deliver_after_keyframes >= window.window_size) {
                 core::ErrorLocation at;
                 at.key = "lidar_backend.loop_closure.deliver_after_keyframes";
                 throw core::Error(
                     core::ErrorKind::kConfig, at,
                     std::to_string(loop.deliver_after_keyframes) +
                         " keyframes must be below backend.window_size (" +
                         std::to_string(window.window_size) +
                         "): a closure handed out that late reaches only the final batch");
               }
               core::SE3 T_body_lidar;
               for (const char* name : {"velodyne", "lidar0", "lidar", "os1", "ouster"}) {
                 if (auto T = s.calibration.BodySensor(name)) {
                   T_body_lidar = *T;
                   break;
                 }
               }
               return std::make_unique<frontends::lidar::LidarFrontend>(o, b, T_body_lidar,
                                                                        s.logger);
             });
  r.Register("visual", "stereo ORB odometry as relative poses with PnP information",
             [](const FrontendSetup& s) {
               frontends::visual::VisualOdometryOptions o;
               s.load_section("visual", core::VisitOf(o));
               frontends::visual::VisualFrontendOptions b;
               s.load_section("visual_backend", core::VisitOf(b));
               if (!s.calibration.stereo)
                 throw core::Error(core::ErrorKind::kConfig, core::ErrorLocation{},
                                   "estimator.frontends: 'visual' needs a stereo calibration, "
                                   "and the dataset has none");
               return std::make_unique<frontends::visual::VisualFrontend>(
                   *s.calibration.stereo, o, b,
                   s.calibration.BodySensor("cam0").value_or(core::SE3()), s.logger);
             });
  return r;
}

}  // namespace fieldslam::backends
