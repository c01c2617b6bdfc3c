// The information of the LiDAR frontend's relative poses (issue 7): the registration's Hessian
// divided by lidar_backend.information_inflation, or by degenerate_information_inflation inside
// a degenerate stretch as the log reports it (docs/LIDAR.md).
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "frontends/lidar/lidar_frontend.hpp"
#include "test/frontends/lidar/lidar_test_support.hpp"
#include "test/support/recording_context.hpp"

namespace fieldslam::frontends::lidar {
namespace {

using testing::Pose;

constexpr core::Timestamp kTenHz = 100'000'000;

double Seconds(core::Timestamp t) { return 1e-9 * static_cast<double>(t); }

// The relative poses of 1 m/s along x through `scene` (predicted with the true motion, 16
// scans, no IMU deskew) and the frontend's counters.
struct Information {
  std::vector<core::RelativePoseConstraint> relative;
  std::map<std::string, double> counts;
};
Information InformationAlong(const testing::Scene& scene, const LidarFrontendOptions& o) {
  const auto truth = [](double t) { return Pose(-5.0 + t, 0.5, 0); };
  LidarFrontend frontend(LidarOdometryOptions{}, o, core::SE3(), core::NullLogger());
  fieldslam::test::RecordingContext ctx;
  ctx.gravity_aligned = true;  // an IMU-like motion model: the frontend predicts with it
  ctx.predict = [&](core::Timestamp stamp) {
    core::NavState s;
    s.stamp_ns = stamp;
    s.T_world_body = truth(Seconds(stamp));
    return std::optional<core::NavState>(s);
  };
  std::optional<core::Timestamp> last;
  for (int k = 0; k < 16; ++k) {
    const double t0 = 0.1 * k;
    core::LidarScan scan = testing::SimulateScanAlong(
        scene, [&](double t) { return truth(t0 + t); }, {}, k * kTenHz);
    frontend.Consume(std::make_shared<const core::LidarScan>(std::move(scan)), ctx);
    for (const core::Timestamp p : ctx.proposals) {
      if (last && p <= *last) continue;
      frontend.OnKeyframe(last, p, ctx);
      last = p;
    }
    ctx.proposals.clear();
  }
  return {ctx.relative, frontend.Diagnostics()};
}

TEST(LidarFrontend, TheInformationIsInflatedMoreInsideADegenerateStretch) {
  // The same registrations handed with information_inflation 3 or 100 (and
  // degenerate_information_inflation 100 in both): a relative pose inside a degenerate stretch
  // hands the same information in both, any other 100 / 3 times more with 3. In the corridor
  // every registered scan is in the stretch, in the courtyard none (the first scan, registered
  // against nothing, is neither degenerate nor in a stretch).
  LidarFrontendOptions low, high;
  low.imu_deskew = high.imu_deskew = false;
  low.information_inflation = 3.0;
  high.information_inflation = 100.0;
  low.degenerate_information_inflation = high.degenerate_information_inflation = 100.0;
  for (const bool corridor : {false, true}) {
    const testing::Scene scene = corridor ? testing::Corridor() : testing::Courtyard();
    const Information a = InformationAlong(scene, low);
    const Information b = InformationAlong(scene, high);
    ASSERT_EQ(a.relative.size(), b.relative.size());
    ASSERT_GE(a.relative.size(), 15u);
    const auto count = [&](const char* key) {
      return a.counts.count(key) ? a.counts.at(key) : 0.0;
    };
    int same = 0, inflated = 0;
    for (std::size_t i = 0; i < a.relative.size(); ++i) {
      EXPECT_TRUE(
          a.relative[i].T_from_to.translation.isApprox(b.relative[i].T_from_to.translation));
      const core::Matrix6d& ia = a.relative[i].information;
      const core::Matrix6d& ib = b.relative[i].information;
      ASSERT_GT(ib.norm(), 0.0);
      if ((ia - ib).norm() < 1e-9 * ib.norm())
        ++same;
      else if ((ia - ib * (100.0 / 3.0)).norm() < 1e-9 * ia.norm())
        ++inflated;
    }
    std::printf("%s: %zu relative poses, %.0f degenerate scans, %.0f in degenerate stretches: "
                "%d with the same information, %d with 100/3 of it\n",
                corridor ? "corridor" : "courtyard", a.relative.size(), count("degenerate_scans"),
                count("scans_in_degenerate_stretches"), same, inflated);
    EXPECT_EQ(same + inflated, static_cast<int>(a.relative.size()));
    EXPECT_EQ(same, static_cast<int>(count("scans_in_degenerate_stretches")));
    EXPECT_EQ(same, corridor ? 15 : 0);
  }
}

}  // namespace
}  // namespace fieldslam::frontends::lidar
