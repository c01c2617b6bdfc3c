// api::System at IMU rate: every measurement of a recording pushed as a driver would, and after
// each IMU sample the state read back (Latest). Timed per IMU sample: from the start of its Push
// to the end of the Latest that returns its state (wall). Push is synchronous: the sample that
// completes a scan's IMU coverage also runs its deskew, registration and any keyframe solve, which
// the tail shows. Also counts the states at the IMU sample's own stamp (IMU-rate output).
//
// Usage: bench_api_latest CONFIG.yaml DATASET_DIR
//   e.g. fieldslam simulate --config configs/sim_canal.yaml --out /tmp/canal --no-camera
//        bench_api_latest configs/lidar_inertial.yaml /tmp/canal
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <variant>
#include <vector>

#include "api/system.hpp"
#include "core/error.hpp"

namespace {

using Clock = std::chrono::steady_clock;

void Print(const char* what, std::vector<double> ms) {
  if (ms.empty()) return;
  std::sort(ms.begin(), ms.end());
  const auto at = [&ms](double q) {
    return ms[static_cast<std::size_t>(q * static_cast<double>(ms.size() - 1))];
  };
  std::printf("  %-34s %7zu  median %7.4f  p90 %7.4f  p99 %7.4f  max %8.3f ms\n", what, ms.size(),
              at(0.5), at(0.9), at(0.99), ms.back());
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = fieldslam;
  if (argc != 3) return std::fprintf(stderr, "usage: %s CONFIG.yaml DATASET_DIR\n", argv[0]), 2;
  try {
    fs::api::Recording recording(argv[2], argv[1]);
    std::vector<fs::core::Measurement> stream;
    while (auto m = recording.Next()) stream.push_back(*m);
    fs::api::SystemOptions options;
    options.config = argv[1];
    options.calibration = recording.calibration();
    fs::api::System system(options);
    std::vector<double> all;
    std::size_t imu = 0, at_stamp = 0;
    const auto t_start = Clock::now();
    for (const auto& m : stream) {
      const auto t0 = Clock::now();
      system.Push(m);
      const auto* sample = std::get_if<fs::core::ImuSample>(&m);
      if (!sample) continue;
      const fs::api::LatestState s = system.Latest();
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      if (s.status == fs::api::TrackingStatus::kInitializing) continue;
      imu += 1;
      at_stamp += s.state.stamp_ns == sample->stamp_ns ? 1 : 0;
      all.push_back(ms);
    }
    const double wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
    system.Finish();
    std::printf(
        "%zu measurements (%.1f s wall); %zu IMU samples after initialization, %zu states "
        "at their own stamp\nPush(IMU sample) + Latest(), wall:\n",
        stream.size(), wall_s, imu, at_stamp);
    Print("every IMU sample", all);
  } catch (const fs::core::Error& e) {
    return std::fprintf(stderr, "error: %s\n", e.what()), 1;
  }
  return 0;
}
