// Window solve time per keyframe at N = 10 with IMU factors and GNSS factors, end to end on a
// simulated canal flight (configs/sim_canal_small.yaml, 120 s, LiDAR and camera off).
// Prints ms per keyframe for the window solve and the marginalization, the final batch, and
// peak RSS. Usage: bench_window [window_size] [work_dir]
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "backends/estimator.hpp"
#include "frontends/builtin_frontends.hpp"
#include "io/dataset.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"

int main(int argc, char** argv) {
  namespace fs = fieldslam;
  const int window = argc > 1 ? std::stoi(argv[1]) : 10;
  const std::string dir = argc > 2 ? argv[2] : "/tmp/fieldslam_bench_window_flight";
  fs::sim::SimOptions sim =
      fs::sim::LoadSimOptions(std::string(FIELDSLAM_SOURCE_DIR) + "/configs/sim_canal_small.yaml");
  sim.duration_s = 120.0;
  sim.lidar.enabled = false;
  sim.camera.enabled = false;
  if (!std::filesystem::exists(dir + "/groundtruth.tum")) fs::sim::GenerateDataset(sim, dir);

  fs::backends::EstimatorOptions eo;
  eo.frontends = {"imu", "gnss"};
  eo.keyframe_max_interval_s = 0.2;  // 5 keyframes per second: a dense window
  fs::backends::WindowOptions wo;
  wo.window_size = window;
  fs::frontends::FrontendSetup setup;
  fs::backends::Estimator estimator(
      eo, wo, fs::frontends::DefaultFrontendRegistry().CreateAll(eo.frontends, setup));
  auto source = fs::io::OpenDataset(dir, {});
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t n = 0;
  while (auto m = source->Next()) {
    estimator.Feed(*m);
    ++n;
  }
  estimator.Finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& t = estimator.timing();
  const auto& solve = t.at("backend").at("solve");
  const auto& marg = t.at("backend").at("marginalize");
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("window N=%d, IMU + GNSS, %zu keyframes, %zu measurements\n", window, solve.count, n);
  std::printf("window solve: %.3f ms per keyframe (max %.3f ms)\n",
              solve.total_ms / static_cast<double>(solve.count), solve.max_ms);
  std::printf("marginalization: %.3f ms per keyframe\n",
              marg.total_ms / static_cast<double>(marg.count));
  if (t.at("backend").count("batch"))
    std::printf("final batch: %.1f ms\n", t.at("backend").at("batch").total_ms);
  std::printf("IMU frontend: %.4f ms per sample\n",
              t.at("imu").at("imu").total_ms / static_cast<double>(t.at("imu").at("imu").count));
  std::printf("whole run: %.2f s wall for %.0f s of data; peak RSS %.1f MiB\n", wall,
              sim.duration_s, static_cast<double>(ru.ru_maxrss) / 1024.0);
  return 0;
}
