// Camera projection of known 3D points, and GNSS error against its reported accuracy.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/geodesy.hpp"
#include "sim/camera_model.hpp"
#include "sim/gnss_model.hpp"

namespace fieldslam::sim {
namespace {

std::shared_ptr<World> GroundWith(const std::vector<Eigen::Vector3d>& balls, bool finalize = true) {
  auto w = std::make_shared<World>(-50.0, -50.0, 0.25, 401, 401);
  for (const auto& b : balls) {
    Primitive p;
    p.center = b;
    p.radii = Eigen::Vector3d::Constant(0.06);
    p.cls = kClassFloating;
    w->AddPrimitive(p);
  }
  if (finalize) w->Finalize();
  return w;
}

TEST(CameraModel, KnownPointsProjectWhereTheyAreRendered) {
  CameraOptions o;
  const CameraModel cam(o);
  // Ray and Project are inverse.
  for (double u : {0.0, 100.5, 376.0, 751.0}) {
    for (double v : {0.0, 240.0, 479.0}) {
      const auto uv = cam.Project(3.7 * cam.Ray(u, v));
      ASSERT_TRUE(uv.has_value());
      EXPECT_NEAR(uv->x(), u, 1e-9);
      EXPECT_NEAR(uv->y(), v, 1e-9);
    }
  }
  // Camera 6 m above the ground looking straight down (z_cam = -z_world, x_cam = x_world).
  const core::SE3 T_world_cam(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),
                              Eigen::Vector3d(1.0, 2.0, 6.0));
  std::vector<Eigen::Vector3d> balls;
  for (double x = -3.0; x <= 3.0; x += 1.5) {
    for (double y = -2.0; y <= 2.0; y += 1.0) balls.emplace_back(1.0 + x, 2.0 + y, 0.3);
  }
  const auto world = GroundWith(balls);
  core::ImageU8 gray, labels;
  cam.Render(*world, T_world_cam, 1, &gray, &labels);
  int checked = 0;
  for (const auto& b : balls) {
    const auto uv = cam.Project(T_world_cam.Inverse() * b);
    ASSERT_TRUE(uv.has_value());
    const int u = static_cast<int>(std::lround(uv->x())),
              v = static_cast<int>(std::lround(uv->y()));
    EXPECT_EQ(labels.at(v, u), kClassFloating) << b.transpose();
    // 0.06 m radius at 5.7 m: ~4.8 px; 10 px away is ground.
    EXPECT_EQ(labels.at(v, std::min(u + 10, o.width - 1)), kClassGround);
    ++checked;
  }
  EXPECT_EQ(checked, 25);
  // Some texture for features: the grey image is not flat.
  double sum = 0, sum2 = 0;
  for (auto p : gray.pixels) {
    sum += p;
    sum2 += static_cast<double>(p) * p;
  }
  const double n = static_cast<double>(gray.pixels.size());
  EXPECT_GT(std::sqrt(sum2 / n - (sum / n) * (sum / n)), 15.0);
}

TEST(GnssModel, ErrorsMatchTheReportedAccuracyOpenSkyAndUnderCanopy) {
  const core::LocalEnuFrame enu(core::Geodetic{38.57, -7.91, 180.0});
  Route r;
  for (double s = 0; s <= 40; s += 1) r.points.emplace_back(s, 0.0, 2.0);
  TrajectoryTiming timing;
  timing.duration_s = 3600.0;
  timing.knot_interval_s = 1.0;
  timing.ramp_s = 3.0;
  timing.gravity_mps2 = 9.81;
  const Trajectory traj(r, timing);
  GnssOptions o;
  o.rate_hz = 10.0;
  for (double cover : {0.0, 1.0}) {
    auto world = GroundWith({}, false);
    world->Finalize();
    if (cover > 0) world->SetCanopyCover(std::vector<float>(100 * 100, 1.0f), 100, 100, 1.0);
    const auto fixes = SimulateGnss(traj, o, *world, enu, 0, 42);
    double s2h = 0, s2v = 0, mean_acc = 0;
    double n = 0;
    std::size_t outliers = 0;
    for (const auto& f : fixes) {
      const Eigen::Vector3d meas =
          enu.ToEnu({f.fix.latitude_deg, f.fix.longitude_deg, f.fix.altitude_m});
      const Eigen::Vector3d e = meas - f.true_enu;
      EXPECT_LT((e - f.error_enu).norm(), 1e-4);
      if (f.outlier) {
        ++outliers;
        continue;
      }
      s2h += (e.x() * e.x() + e.y() * e.y()) /
             (2 * f.fix.horizontal_accuracy_m * f.fix.horizontal_accuracy_m);
      s2v += e.z() * e.z() / (f.fix.vertical_accuracy_m * f.fix.vertical_accuracy_m);
      mean_acc += f.fix.horizontal_accuracy_m;
      ++n;
    }
    const double nh = std::sqrt(s2h / n), nv = std::sqrt(s2v / n);
    const double kept = static_cast<double>(fixes.size()) / (3600.0 * o.rate_hz + 1);
    std::printf(
        "cover %.0f: %zu fixes (%.1f%% kept), %zu outliers, normalized error h %.3f v %.3f, "
        "mean h accuracy %.3f m\n",
        cover, fixes.size(), 100 * kept, outliers, nh, nv, mean_acc / n);
    EXPECT_NEAR(nh, 1.0, 0.05);
    EXPECT_NEAR(nv, 1.0, 0.05);
    const double out_rate = static_cast<double>(outliers) / static_cast<double>(fixes.size());
    EXPECT_NEAR(out_rate, o.outlier_probability, 0.003);
    if (cover > 0) {
      EXPECT_GT(mean_acc / n, 3.0 * o.horizontal_sigma_m);
      EXPECT_LT(kept, 0.95);
    } else {
      EXPECT_NEAR(mean_acc / n, o.horizontal_sigma_m, 0.1 * o.horizontal_sigma_m);
      EXPECT_GT(kept, 0.95);
    }
  }
}

}  // namespace
}  // namespace fieldslam::sim
