// Stereo + IMU without GNSS on a simulated canal flight (issue 8): APE within 1 % of the
// distance travelled, and a 1 s camera blackout survived (configs/sim_stereo_imu.yaml).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "eval/evaluate.hpp"
#include "io/trajectory_io.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"
#include "test/backends/run_support.hpp"

namespace fieldslam {
namespace {

using test::Configs;

/// configs/sim_canal_small.yaml for 15 s with the stereo camera, no LiDAR.
const std::string& Flight() {
  static const std::string dir = test::GenerateFlight(
      "sim_canal_small.yaml", "sim_canal_stereo_flight", [](sim::SimOptions& o) {
        o.duration_s = 15.0;
        o.lidar.enabled = false;
      });
  return dir;
}

eval::EvalResult Ape(const core::Trajectory& est) {
  eval::EvalOptions o;
  o.alignment.mode = eval::AlignmentMode::kSE3;
  return eval::Evaluate(io::ReadTum(Flight() + "/groundtruth.tum"), io::FromTrajectory(est, "e"),
                        o);
}

TEST(SimStereoImu, ApeWithinOnePercentOfTheDistance) {
  const auto run = test::RunConfig(Configs() + "sim_stereo_imu.yaml", Flight());
  const eval::EvalResult ape = Ape(run.trajectory);
  std::printf("sim canal, stereo + IMU, no GNSS: APE %.3f m over %.1f m (%.2f %%)\n",
              ape.stats.rmse, ape.ref_path_length_m,
              100.0 * ape.stats.rmse / ape.ref_path_length_m);
  EXPECT_LE(ape.stats.rmse, 0.01 * ape.ref_path_length_m);
}

TEST(SimStereoImu, SurvivesAOneSecondCameraBlackout) {
  const std::string& dir = Flight();
  const core::Timestamp t0 = sim::SimOptions{}.start_time_ns;
  const auto dark = [t0](const core::Measurement& m) {
    if (std::string(core::KindOf(m)) != "stereo") return true;
    const double t = static_cast<double>(core::StampOf(m) - t0) * 1e-9;
    return !(t >= 7.0 && t < 8.0);
  };
  const auto run = test::RunConfig(Configs() + "sim_stereo_imu.yaml", dir, {}, dark);
  const eval::EvalResult ape = Ape(run.trajectory);
  double after = 0.0;
  for (std::size_t i = 0; i < ape.errors.size(); ++i)
    if (ape.error_times_s[i] > 8.0) after = std::max(after, ape.errors[i]);
  std::printf(
      "sim canal, stereo + IMU, camera dark 7-8 s: APE %.3f m over %.1f m; max error "
      "after the blackout %.3f m\n",
      ape.stats.rmse, ape.ref_path_length_m, after);
  EXPECT_LE(ape.stats.rmse, 0.01 * ape.ref_path_length_m);
  EXPECT_LT(after, 1.0);
}

}  // namespace
}  // namespace fieldslam
