// Memory of a long run: a simulated flight streamed straight from the simulator into the
// estimator (no dataset on disk), the resident set sampled every minute of data.
//
// The flight: sim options from a config (default configs/sim_canal.yaml, the 600 m canal) with
// sim.duration_s set to --hours; IMU and GNSS are simulated up front (their logs are small and
// held in memory, counted in the baseline), every LiDAR scan is ray-cast when its time comes
// and handed to the estimator, never stored. The estimator is the config's (default
// configs/lidar_inertial_gnss.yaml), built on the calibration of a 2 s dataset the simulator
// writes to a temporary folder (the only files written).
//
// Printed: the RSS before the estimator starts (the flight's logs), then per 10 minutes of
// data the RSS, keyframes and wall time; at the end the peak (VmHWM), the growth per hour
// (least-squares slope of RSS over the second half of the run) and the peak of the estimator
// alone (peak minus baseline).
//
// Usage: bench_stream_memory [--hours H] [--sim CONFIG] [--config CONFIG] [--no-lidar]
//                            [--set key=value ...]   (sim.* keys go to the simulator)
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "backends/estimator.hpp"
#include "core/config.hpp"
#include "frontends/builtin_frontends.hpp"
#include "io/dataset.hpp"
#include "sim/dataset.hpp"
#include "sim/gnss_model.hpp"
#include "sim/imu_model.hpp"
#include "sim/lidar_model.hpp"
#include "sim/random.hpp"
#include "sim/sim_options.hpp"

namespace {

namespace fs = fieldslam;
using Clock = std::chrono::steady_clock;

// A field of /proc/self/status in MiB (VmRSS, VmHWM).
double StatusMiB(const char* field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(field);
  while (std::getline(in, line)) {
    if (line.compare(0, n, field) == 0) return std::atof(line.c_str() + n + 1) / 1024.0;
  }
  return 0.0;
}

struct Args {
  double hours = 1.0;
  std::string sim = std::string(FIELDSLAM_SOURCE_DIR) + "/configs/sim_canal.yaml";
  std::string config = std::string(FIELDSLAM_SOURCE_DIR) + "/configs/lidar_inertial_gnss.yaml";
  bool lidar = true;
  std::vector<fs::core::ConfigOverride> sim_sets, sets;
};

Args Parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    const bool has_value = i + 1 < argc;
    if (s == "--hours" && has_value) {
      a.hours = std::atof(argv[++i]);
    } else if (s == "--sim" && has_value) {
      a.sim = argv[++i];
    } else if (s == "--config" && has_value) {
      a.config = argv[++i];
    } else if (s == "--no-lidar") {
      a.lidar = false;
    } else if (s == "--set" && has_value) {
      const auto o = fs::core::ParseOverride(argv[++i]);
      (o.key.rfind("sim.", 0) == 0 ? a.sim_sets : a.sets).push_back(o);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--hours H] [--sim C] [--config C] [--no-lidar] [--set k=v]\n",
                   argv[0]);
      std::exit(2);
    }
  }
  return a;
}

// The estimator of `config`, on the calibration of a short dataset of the same sim options.
std::unique_ptr<fs::backends::Estimator> MakeEstimator(const Args& a, fs::sim::SimOptions options) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("fieldslam_stream_memory_" + std::to_string(getpid())))
                              .string();
  options.duration_s = 2.0;
  options.camera.enabled = false;
  fs::sim::GenerateDataset(options, dir);
  const auto eo =
      fs::core::LoadConfigSection<fs::backends::EstimatorOptions>(a.config, "estimator", a.sets);
  const auto wo =
      fs::core::LoadConfigSection<fs::backends::WindowOptions>(a.config, "backend", a.sets);
  fs::frontends::FrontendSetup setup;
  setup.load_section = [&](const std::string& section, const fs::core::VisitFn& visit) {
    fs::core::LoadYamlSection(a.config, section, a.sets, visit);
  };
  setup.calibration = fs::io::InspectDataset(dir).calibration;
  setup.window_size = wo.window_size;
  auto estimator = std::make_unique<fs::backends::Estimator>(
      eo, wo, fs::frontends::DefaultFrontendRegistry().CreateAll(eo.frontends, setup));
  std::filesystem::remove_all(dir);
  return estimator;
}

std::shared_ptr<const fs::core::LidarScan> ToScan(const fs::sim::LidarSimScan& sim) {
  auto scan = std::make_shared<fs::core::LidarScan>();
  scan->stamp_ns = sim.stamp_ns;
  scan->has_point_time = true;
  scan->has_ring = true;
  scan->source = "simulator";
  scan->points.reserve(sim.points.size());
  for (const auto& p : sim.points) {
    fs::core::LidarPoint q;
    q.position = p.position;
    q.intensity = p.intensity;
    q.ring = p.ring;
    q.time_offset_ns = static_cast<std::int32_t>(std::lround(p.time_s * 1e9));
    scan->points.push_back(q);
  }
  return scan;
}

// Least-squares slope of y over x.
double Slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(x.size());
  my /= static_cast<double>(x.size());
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxx > 0 ? sxy / sxx : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = Parse(argc, argv);
  std::vector<fs::core::ConfigOverride> sim_sets = a.sim_sets;
  sim_sets.push_back({"sim.duration_s", std::to_string(a.hours * 3600.0)});
  sim_sets.push_back({"sim.camera.enabled", "false"});
  if (!a.lidar) sim_sets.push_back({"sim.lidar.enabled", "false"});
  const fs::sim::SimOptions options = fs::sim::LoadSimOptions(a.sim, sim_sets);
  auto estimator = MakeEstimator(a, options);

  const auto t_start = Clock::now();
  const fs::sim::Flight flight = fs::sim::PrepareFlight(options);
  const fs::sim::SimOptions& o = flight.options;
  const std::uint64_t seed = fs::sim::NoiseSeed(o);
  fs::sim::ImuLog imu = fs::sim::SimulateImu(*flight.trajectory, o.imu, o.start_time_ns,
                                             fs::sim::StreamSeed(seed, 200));
  std::vector<Eigen::Vector3d>().swap(imu.gyro_bias);
  std::vector<Eigen::Vector3d>().swap(imu.accel_bias);
  const auto fixes =
      fs::sim::SimulateGnss(*flight.trajectory, o.gnss, *flight.scene->world, *flight.enu,
                            o.start_time_ns, fs::sim::StreamSeed(seed, 400));
  const fs::sim::LidarModel model(o.lidar);
  const fs::core::SE3 T_body_lidar = fs::sim::PoseFromXyzRpyDeg(o.lidar.T_body_sensor, "lidar");
  const double period = 1.0 / o.lidar.rate_hz;
  const auto n_scans = a.lidar ? static_cast<std::int64_t>(std::floor(
                                     (flight.trajectory->duration() - period) * o.lidar.rate_hz)) +
                                     1
                               : 0;
  const double baseline = StatusMiB("VmRSS:");
  std::printf(
      "flight: %.2f h, %zu IMU samples, %zu GNSS fixes, %lld LiDAR scans (ray-cast on the "
      "fly); RSS before the estimator %.1f MiB (the flight's logs and world)\n",
      a.hours, imu.samples.size(), fixes.size(), static_cast<long long>(n_scans), baseline);
  std::fflush(stdout);

  std::vector<double> t_min, rss_mib;
  std::size_t g = 0;
  std::int64_t k = 0;
  double next_sample_s = 0.0;
  const fs::core::Timestamp t0 = o.start_time_ns;
  for (const auto& s : imu.samples) {
    while (k < n_scans && fs::sim::SampleStamp(t0, k, o.lidar.rate_hz) <= s.stamp_ns) {
      const auto stamp = fs::sim::SampleStamp(t0, k, o.lidar.rate_hz);
      estimator->Feed(
          ToScan(model.Simulate(*flight.scene->world, *flight.trajectory, T_body_lidar,
                                static_cast<double>(k) / o.lidar.rate_hz, stamp,
                                fs::sim::StreamSeed(seed, 300, static_cast<std::uint64_t>(k)))));
      ++k;
    }
    while (g < fixes.size() && fixes[g].fix.stamp_ns <= s.stamp_ns) estimator->Feed(fixes[g++].fix);
    estimator->Feed(s);
    const double t_s = static_cast<double>(s.stamp_ns - t0) * 1e-9;
    if (t_s >= next_sample_s) {
      t_min.push_back(t_s / 60.0);
      rss_mib.push_back(StatusMiB("VmRSS:"));
      if (static_cast<int>(std::lround(t_s)) % 600 == 0) {
        std::printf("  t=%6.0f s  RSS %7.1f MiB  keyframes %6zu  wall %6.0f s\n", t_s,
                    rss_mib.back(), estimator->Keyframes().size(),
                    std::chrono::duration<double>(Clock::now() - t_start).count());
        std::fflush(stdout);
      }
      next_sample_s += 60.0;
    }
  }
  estimator->Finish();
  const double after_finish = StatusMiB("VmRSS:");
  const double peak = StatusMiB("VmHWM:");
  const std::size_t half = t_min.size() / 2;
  const std::vector<double> x(t_min.begin() + static_cast<std::ptrdiff_t>(half), t_min.end());
  const std::vector<double> y(rss_mib.begin() + static_cast<std::ptrdiff_t>(half), rss_mib.end());
  const double growth_per_h = x.size() >= 2 ? Slope(x, y) * 60.0 : 0.0;
  std::printf(
      "peak RSS %.1f MiB (estimator alone %.1f MiB); RSS at the end of the stream %.1f "
      "MiB, after the final batch %.1f MiB; growth over the second half %.1f MiB per "
      "hour; %zu keyframes, %.0f s wall\n",
      peak, peak - baseline, rss_mib.empty() ? 0.0 : rss_mib.back(), after_finish, growth_per_h,
      estimator->Keyframes().size(), std::chrono::duration<double>(Clock::now() - t_start).count());
  return 0;
}
