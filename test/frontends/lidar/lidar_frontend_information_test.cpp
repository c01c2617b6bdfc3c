// The information of the LiDAR frontend's relative poses: the registration's Hessian
// divided by lidar_frontend.information_inflation, or by degenerate_information_inflation inside
// a degenerate stretch as the log reports it (docs/LIDAR.md).
#include <gtest/gtest.h>

#include <algorithm>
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

// The relative poses of `speed` m/s along x from x0 through `scene` (predicted with the true
// motion, `scans` scans, no IMU deskew), the frontend's counters and its log.
struct Information {
  std::vector<core::RelativePoseConstraint> relative;
  core::Counters counts;
  std::vector<std::string> log;
};
Information InformationAlong(const testing::Scene& scene, const LidarFrontendOptions& o,
                             double x0 = -5.0, double speed = 1.0, int scans = 16,
                             const testing::SensorModel& model = {}) {
  const auto truth = [&](double t) { return Pose(x0 + speed * t, 0.5, 0); };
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
  for (int k = 0; k < scans; ++k) {
    const double t0 = 0.1 * k;
    core::LidarScan scan = testing::SimulateScanAlong(
        scene, [&](double t) { return truth(t0 + t); }, model, k * kTenHz);
    frontend.Consume(std::make_shared<const core::LidarScan>(std::move(scan)), ctx);
    for (const core::Timestamp p : ctx.proposals) {
      if (last && p <= *last) continue;
      frontend.OnKeyframe(last, p, ctx);
      last = p;
    }
    ctx.proposals.clear();
  }
  std::vector<std::string> log;
  for (const auto& r : ctx.logger->records()) log.push_back(r.message);
  return {ctx.relative, frontend.Diagnostics(), log};
}

// The relative poses of two runs differing only in information_inflation (3 / 100, the
// degenerate inflation 100 in both): +1 where the information is the same (inside a degenerate
// stretch), -1 where it is 100/3 times more with 3, 0 otherwise.
std::vector<int> CompareInflations(const Information& a, const Information& b) {
  std::vector<int> out;
  for (std::size_t i = 0; i < a.relative.size() && i < b.relative.size(); ++i) {
    const core::Matrix6d& ia = a.relative[i].information;
    const core::Matrix6d& ib = b.relative[i].information;
    if (ib.norm() > 0.0 && (ia - ib).norm() < 1e-9 * ib.norm())
      out.push_back(1);
    else if (ib.norm() > 0.0 && (ia - ib * (100.0 / 3.0)).norm() < 1e-9 * ia.norm())
      out.push_back(-1);
    else
      out.push_back(0);
  }
  return out;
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
    const auto count = [&](const char* key) { return a.counts.ValueOr(key, 0.0); };
    for (std::size_t i = 0; i < a.relative.size(); ++i) {
      EXPECT_TRUE(
          a.relative[i].T_from_to.translation.isApprox(b.relative[i].T_from_to.translation));
      ASSERT_GT(b.relative[i].information.norm(), 0.0);
    }
    const std::vector<int> kind = CompareInflations(a, b);
    const int same = static_cast<int>(std::count(kind.begin(), kind.end(), 1));
    const int inflated = static_cast<int>(std::count(kind.begin(), kind.end(), -1));
    std::printf(
        "%s: %zu relative poses, %.0f degenerate scans, %.0f in degenerate stretches: "
        "%d with the same information, %d with 100/3 of it\n",
        corridor ? "corridor" : "courtyard", a.relative.size(), count("degenerate_scans"),
        count("scans_in_degenerate_stretches"), same, inflated);
    EXPECT_EQ(same + inflated, static_cast<int>(a.relative.size()));
    EXPECT_EQ(same, static_cast<int>(count("scans_in_degenerate_stretches")));
    EXPECT_EQ(same, corridor ? 15 : 0);
  }
}

TEST(LidarFrontend, ADegenerateStretchEndsAfterTenWellConstrainedScans) {
  // Out of a long corridor (degenerate along it) into a courtyard: the stretch the log opens at
  // the first degenerate scan ends at the 10th well-constrained scan in a row, which is its last;
  // the relative poses inside it take degenerate_information_inflation, the ones after it
  // information_inflation, and the counter counts the stretch as the log does.
  testing::Scene scene = testing::Courtyard();
  // The courtyard moved 30 m along x; its west wall (now at x = 10) opened where the corridor
  // (y = +-3) comes in.
  for (auto& w : scene.walls) {
    w.from.x() += 30.0;
    w.to.x() += 30.0;
  }
  for (auto& p : scene.poles) p.center.x() += 30.0;
  for (auto& b : scene.boxes) {
    b.lo.x() += 30.0;
    b.hi.x() += 30.0;
  }
  scene.walls.erase(scene.walls.begin() + 3);
  scene.walls.push_back({{10, 25}, {10, 3}, 7.0});
  scene.walls.push_back({{10, -3}, {10, -15}, 7.0});
  scene.walls.push_back({{-500, -3}, {10, -3}, 4.0});
  scene.walls.push_back({{-500, 3}, {10, 3}, 4.0});
  testing::SensorModel model;
  model.max_range = 25.0;  // the courtyard out of sight from the corridor's far part
  LidarFrontendOptions low, high;
  low.imu_deskew = high.imu_deskew = false;
  low.information_inflation = 3.0;
  high.information_inflation = 100.0;
  low.degenerate_information_inflation = high.degenerate_information_inflation = 100.0;
  // 8 m/s from x = -30 for 7 s: 40 m of corridor, then 15 m into the courtyard.
  const Information a = InformationAlong(scene, low, -30.0, 8.0, 70, model);
  const Information b = InformationAlong(scene, high, -30.0, 8.0, 70, model);
  ASSERT_EQ(a.relative.size(), b.relative.size());
  ASSERT_GE(a.relative.size(), 69u);
  const std::vector<int> kind = CompareInflations(a, b);
  const int in_stretch = static_cast<int>(std::count(kind.begin(), kind.end(), 1));
  const int after = static_cast<int>(std::count(kind.begin(), kind.end(), -1));
  std::string pattern;
  for (const int k : kind) pattern += k == 1 ? 'S' : (k == -1 ? 'w' : '?');
  std::printf("70 scans, corridor to courtyard: %s (S: in the stretch, w: after it)\n",
              pattern.c_str());
  // One stretch, from the first registered scan, then only well-constrained ones.
  EXPECT_EQ(in_stretch + after, static_cast<int>(kind.size()));
  EXPECT_GE(in_stretch, 20);
  EXPECT_GE(after, 10);
  EXPECT_EQ(pattern.find('w'), static_cast<std::size_t>(in_stretch));
  EXPECT_EQ(a.counts.at("scans_in_degenerate_stretches"), in_stretch);
  int opened = 0, closed = 0;
  std::string closing;
  for (const std::string& m : a.log) {
    if (m.find("is degenerate") != std::string::npos) ++opened;
    if (m.find("well constrained again") != std::string::npos) {
      ++closed;
      closing = m;
    }
  }
  EXPECT_EQ(opened, 1);
  EXPECT_EQ(closed, 1);
  // The stretch ends at the 10th well-constrained scan in a row: the corridor's scans are all
  // degenerate, so every scan of the stretch but its last 10 is.
  const int degenerate = static_cast<int>(a.counts.at("degenerate_scans"));
  EXPECT_EQ(degenerate, in_stretch - LidarFrontendOptions::kWellConstrainedStreak);
  // The log counts the scans of the stretch as the counter does, the closing scan among them.
  EXPECT_NE(closing.find("(" + std::to_string(degenerate) + " of the " +
                         std::to_string(in_stretch) + " scans"),
            std::string::npos)
      << closing;
}

}  // namespace
}  // namespace fieldslam::frontends::lidar
