// Simulator speed: one LiDAR sweep, one stereo frame, and the end-to-end budgets
// (a 60 s canal flight without the camera < 20 s, with stereo at 10 Hz < 2 min).
//   build-bench/bench/sim/bench_sim --benchmark_filter=Sweep|Frame
//   build-bench/bench/sim/bench_sim --benchmark_filter=Canal60s
#include <benchmark/benchmark.h>

#include <filesystem>

#include "core/geodesy.hpp"
#include "sim/camera_model.hpp"
#include "sim/dataset.hpp"
#include "sim/lidar_model.hpp"
#include "sim/scene.hpp"

namespace fieldslam::sim {
namespace {

struct CanalFixture {
  SimOptions options;
  Scene scene;
  std::unique_ptr<Trajectory> trajectory;
  CanalFixture() {
    const core::LocalEnuFrame enu(core::Geodetic{
        options.origin.latitude_deg, options.origin.longitude_deg, options.origin.altitude_m});
    scene = BuildScene(options, enu);
    TrajectoryTiming timing;
    timing.duration_s = options.duration_s;
    trajectory = std::make_unique<Trajectory>(scene.route, timing);
  }
};

CanalFixture& Canal() {
  static CanalFixture fixture;
  return fixture;
}

void BM_LidarSweepVlp16Canal(benchmark::State& state) {
  auto& f = Canal();
  const LidarModel model(f.options.lidar);
  const core::SE3 mount = PoseFromXyzRpyDeg(f.options.lidar.T_body_sensor, "lidar");
  double t = 5.0;
  std::size_t points = 0;
  for (auto _ : state) {
    const LidarSimScan scan = model.Simulate(*f.scene.world, *f.trajectory, mount, t, 0, 1);
    points += scan.points.size();
    t = t > 50.0 ? 5.0 : t + 0.1;
  }
  state.counters["rays/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * model.columns() * f.options.lidar.rings,
      benchmark::Counter::kIsRate);
  state.counters["points"] = static_cast<double>(points) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_LidarSweepVlp16Canal)->Unit(benchmark::kMillisecond);

void BM_StereoFrameCanal(benchmark::State& state) {
  auto& f = Canal();
  const CameraModel cam(f.options.camera);
  const core::SE3 mount = PoseFromXyzRpyDeg(f.options.camera.T_body_sensor, "camera");
  double t = 5.0;
  core::ImageU8 gray, labels;
  for (auto _ : state) {
    const core::SE3 T = f.trajectory->Pose(t) * mount;
    cam.Render(*f.scene.world, T, 1, &gray, &labels);
    cam.Render(*f.scene.world, T, 2, &gray, nullptr);
    t = t > 50.0 ? 5.0 : t + 0.1;
  }
  state.counters["px/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * 2.0 *
                                                  f.options.camera.width * f.options.camera.height,
                                              benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StereoFrameCanal)->Unit(benchmark::kMillisecond);

void RunCanal60s(benchmark::State& state, bool camera) {
  SimOptions o;
  o.camera.enabled = camera;
  const std::string dir = (std::filesystem::temp_directory_path() / "fieldslam_bench_sim").string();
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    const DatasetSummary s = GenerateDataset(o, dir);
    state.counters["scans"] = static_cast<double>(s.lidar_scans);
    state.counters["frames"] = static_cast<double>(s.camera_frames);
  }
  std::filesystem::remove_all(dir);
}
void BM_Canal60sNoCamera(benchmark::State& state) { RunCanal60s(state, false); }
void BM_Canal60sAllSensors(benchmark::State& state) { RunCanal60s(state, true); }
BENCHMARK(BM_Canal60sNoCamera)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_Canal60sAllSensors)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace fieldslam::sim

BENCHMARK_MAIN();
