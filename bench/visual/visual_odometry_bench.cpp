// Visual frontend speed per stereo frame, 1 OpenCV thread: the EuRoC V1_01 excerpt (752x480,
// unrectified, remapped) and KITTI 06 frames 0-50 (1226x370, rectified). Each run starts a
// fresh StereoOdometry with the default `visual:` options and feeds the frames read beforehand
// (reading and decoding the PNGs is not timed). Prints the median wall and thread-CPU ms per
// frame and the median of every stage, over all frames of all runs (the first frame of each
// run, which only bootstraps the map, included).
//
//   visual_odometry_bench [--runs=N]  (then the Google Benchmark registrations run as usual)
//   FIELDSLAM_VISUAL_OPTIONS=file.yaml visual_odometry_bench  (other settings)
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/core/utility.hpp>
#include <string>
#include <variant>
#include <vector>

#include "frontends/visual/stereo_odometry.hpp"
#include "io/euroc_source.hpp"
#include "io/kitti_source.hpp"

namespace {

using fieldslam::core::StereoCalibration;
using fieldslam::core::StereoFrame;
using fieldslam::frontends::visual::StereoOdometry;
using fieldslam::frontends::visual::VisualOdometryOptions;
using fieldslam::frontends::visual::VisualOdometryResult;

struct Sequence {
  std::string name;
  StereoCalibration calibration;
  std::vector<StereoFrame> frames;
};

void Collect(fieldslam::io::MeasurementSource& source, Sequence* out) {
  while (auto m = source.Next()) {
    if (const auto* f = std::get_if<std::shared_ptr<const StereoFrame>>(&*m)) {
      out->frames.push_back(**f);
    }
  }
}

Sequence LoadEuroc() {
  Sequence s;
  s.name = "EuRoC V1_01 excerpt 752x480";
  const std::string path = std::string(FIELDSLAM_SHARED_DATA_DIR) + "/euroc_v101_excerpt";
  fieldslam::io::EurocSourceOptions options;
  options.imu = false;
  auto source = fieldslam::io::OpenEuroc(path, options);
  Collect(*source, &s);
  s.calibration = *fieldslam::io::ReadEurocCalibration(fieldslam::io::FindEurocLayout(path)).stereo;
  return s;
}

Sequence LoadKitti() {
  Sequence s;
  s.name = "KITTI 06 frames 0-50 1226x370";
  const std::string path = std::string(FIELDSLAM_SHARED_DATA_DIR) + "/kitti06_stereo";
  fieldslam::io::KittiSourceOptions options;
  options.sequence = "06";
  options.lidar = false;
  auto source = fieldslam::io::OpenKitti(path, options);
  Collect(*source, &s);
  const auto layout = fieldslam::io::FindKittiLayout(path, "06");
  const int w = s.frames.empty() ? 0 : s.frames.front().left.width;
  const int h = s.frames.empty() ? 0 : s.frames.front().left.height;
  s.calibration =
      *fieldslam::io::ToRigCalibration(fieldslam::io::ReadKittiCalibration(layout.calib_path), w, h)
           .stereo;
  return s;
}

// The default options, or the YAML file (keys of the `visual:` section) named by
// FIELDSLAM_VISUAL_OPTIONS, for timing other settings without rebuilding.
VisualOdometryOptions Options() {
  const char* path = std::getenv("FIELDSLAM_VISUAL_OPTIONS");
  if (path == nullptr || *path == '\0') return {};
  return fieldslam::core::LoadConfigFile<VisualOdometryOptions>(path);
}

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void Report(const Sequence& s, int runs) {
  if (s.frames.empty()) {
    std::printf("%s: no frames (shared data missing)\n", s.name.c_str());
    return;
  }
  std::vector<double> wall, cpu, rectify, features, stereo, tracking, map;
  int lost = 0;
  for (int run = 0; run < runs; ++run) {
    StereoOdometry odometry(s.calibration, Options());
    for (const auto& frame : s.frames) {
      const double c0 = ThreadCpuMs();
      const auto t0 = std::chrono::steady_clock::now();
      const VisualOdometryResult r = odometry.Track(frame);
      const auto t1 = std::chrono::steady_clock::now();
      cpu.push_back(ThreadCpuMs() - c0);
      wall.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      rectify.push_back(r.diagnostics.rectify_ms);
      features.push_back(r.diagnostics.features_ms);
      stereo.push_back(r.diagnostics.stereo_ms);
      tracking.push_back(r.diagnostics.tracking_ms);
      map.push_back(r.diagnostics.map_ms);
      lost += r.status == fieldslam::frontends::visual::TrackingStatus::kLost ? 1 : 0;
    }
  }
  std::printf(
      "%s, %d runs x %zu frames, 1 thread: median %.2f ms/frame wall (CPU %.2f ms); "
      "stages rectify %.2f, ORB both images %.2f, stereo %.2f, tracking %.2f, map %.2f "
      "ms; lost frames %d\n",
      s.name.c_str(), runs, s.frames.size(), Median(wall), Median(cpu), Median(rectify),
      Median(features), Median(stereo), Median(tracking), Median(map), lost);
}

void BM_EurocFrame(benchmark::State& state) {
  static const Sequence s = LoadEuroc();
  if (s.frames.empty()) {
    state.SkipWithError("shared data missing");
    return;
  }
  StereoOdometry odometry(s.calibration, Options());
  std::size_t k = 0;
  fieldslam::core::StereoFrame frame = s.frames.front();
  for (auto _ : state) {
    // The excerpt is still, so cycling its images keeps a valid motion; stamps keep increasing.
    state.PauseTiming();
    const auto& src = s.frames[k % s.frames.size()];
    frame.left = src.left;
    frame.right = src.right;
    frame.stamp_ns = s.frames.front().stamp_ns + static_cast<std::int64_t>(k) * 50'000'000LL;
    state.ResumeTiming();
    benchmark::DoNotOptimize(odometry.Track(frame));
    ++k;
  }
}
BENCHMARK(BM_EurocFrame)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  int runs = 5;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--runs=", 7) == 0) runs = std::max(1, std::atoi(argv[i] + 7));
  }
  Report(LoadEuroc(), runs);
  Report(LoadKitti(), runs);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
