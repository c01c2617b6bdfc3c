// LiDAR odometry speed on the six KITTI 00 scans (../shared/data/kitti_scans): median ms per
// scan with 1 and 2 TBB threads. Each run starts a fresh pipeline and feeds the six scans;
// reading the files is not timed; the first scan (map start, no registration) is not counted.
//
//   lidar_odometry_bench [--runs=N]  (then the Google Benchmark registrations run as usual)
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "frontends/lidar/lidar_odometry.hpp"
#include "io/dataset.hpp"

namespace {

using fieldslam::core::LidarScan;
using fieldslam::frontends::lidar::LidarOdometry;
using fieldslam::frontends::lidar::LidarOdometryOptions;

// The scans of a shared scan folder through io's scan-folder source (file order, 10 Hz index
// stamps); none when the shared data is absent.
std::vector<LidarScan> LoadFolder(const std::string& name) {
  std::vector<LidarScan> scans;
  const std::string dir = std::string(FIELDSLAM_SHARED_DATA_DIR) + "/" + name;
  if (!std::filesystem::is_directory(dir)) return scans;
  auto source = fieldslam::io::OpenDataset(dir);
  while (auto m = source->Next()) {
    scans.push_back(*std::get<std::shared_ptr<const LidarScan>>(*m));
  }
  return scans;
}

std::vector<LidarScan> LoadKitti() { return LoadFolder("kitti_scans"); }

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

// Per-scan wall times (ms) of one run over the sequence, first scan excluded; with `cpu_ms`,
// also the calling thread's CPU time per scan (all the work with 1 thread: TBB runs the
// arena's work in the calling thread), which the other builds on a busy machine inflate less.
std::vector<double> RunOnce(const std::vector<LidarScan>& scans, int threads,
                            std::vector<double>* cpu_ms = nullptr,
                            const std::string& deskew_model = LidarOdometryOptions().deskew_model) {
  LidarOdometryOptions options;
  options.num_threads = threads;
  options.deskew_model = deskew_model;
  LidarOdometry odometry(options);
  std::vector<double> ms;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const double c0 = ThreadCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(odometry.RegisterScan(scans[k]));
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = ThreadCpuMs();
    if (k > 0) {
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      if (cpu_ms != nullptr) cpu_ms->push_back(c1 - c0);
    }
  }
  return ms;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

void BM_LidarOdometryKitti(benchmark::State& state) {
  static const std::vector<LidarScan> scans = LoadKitti();
  if (scans.size() < 2) {
    state.SkipWithError("kitti_scans not found");
    return;
  }
  for (auto _ : state) {
    const std::vector<double> ms = RunOnce(scans, static_cast<int>(state.range(0)));
    state.counters["median_ms_per_scan"] = Median(ms);
  }
}
BENCHMARK(BM_LidarOdometryKitti)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

int main(int argc, char** argv) {
  int runs = 10;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--runs=", 7) == 0) runs = std::atoi(argv[i] + 7);
  }
  const std::vector<LidarScan> scans = LoadKitti();
  if (scans.size() < 2) {
    std::fprintf(stderr, "kitti_scans not found below %s\n", FIELDSLAM_SHARED_DATA_DIR);
    return 1;
  }
  for (const int threads : {1, 2}) {
    std::vector<double> all, run_medians, cpu;
    for (int r = 0; r < runs; ++r) {
      const std::vector<double> ms = RunOnce(scans, threads, threads == 1 ? &cpu : nullptr);
      all.insert(all.end(), ms.begin(), ms.end());
      run_medians.push_back(Median(ms));
    }
    std::printf(
        "threads %d: median %.2f ms/scan over %zu scans (%d runs); best run median %.2f ms\n",
        threads, Median(all), all.size(), runs,
        *std::min_element(run_medians.begin(), run_medians.end()));
    if (!cpu.empty()) std::printf("threads 1: median CPU time %.2f ms/scan\n", Median(cpu));
  }
  // The moving Ouster (per-point time, 107k points, 2 timed scans a run): the cost of the
  // deskew models, 1 thread.
  const std::vector<LidarScan> ouster = LoadFolder("ouster_moving");
  for (const std::string model : {"continuous_time", "constant_velocity"}) {
    if (ouster.size() < 2) break;
    // Scan 1 also re-deskews the first scan (rounds); scans 2+ are the steady state.
    std::vector<double> first, later, first_cpu, later_cpu;
    for (int r = 0; r < runs; ++r) {
      std::vector<double> cpu;
      const std::vector<double> ms = RunOnce(ouster, 1, &cpu, model);
      first.push_back(ms[0]);
      first_cpu.push_back(cpu[0]);
      later.insert(later.end(), ms.begin() + 1, ms.end());
      later_cpu.insert(later_cpu.end(), cpu.begin() + 1, cpu.end());
    }
    std::printf(
        "ouster %s, threads 1: scan 1 median %.1f ms (CPU %.1f), scans 2+ median %.1f ms (CPU "
        "%.1f) over %d runs\n",
        model.c_str(), Median(first), Median(first_cpu), Median(later), Median(later_cpu), runs);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
