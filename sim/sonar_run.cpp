// RunSonar: an HC-SR04-like ranger, nearest echo within its cone (17 rays), 2-400 cm.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/atomic_file.hpp"
#include "core/units.hpp"
#include "sim/dataset_files.hpp"
#include "sim/faults.hpp"
#include "sim/imu_model.hpp"
#include "sim/random.hpp"
#include "sim/sensor_runs.hpp"

namespace fieldslam::sim {

void RunSonar(const std::string& dir, const SimOptions& options, const Scene& scene,
              const Trajectory& trajectory, DatasetSummary* summary) {
  const SonarOptions& o = options.sonar;
  const core::SE3 T_body_sonar = PoseFromXyzRpyDeg(o.T_body_sensor, "sim.sonar.T_body_sensor");
  Rng rng(StreamSeed(NoiseSeed(options), 800));
  // Beam directions in the sensor frame: axis +x, two rings inside the half cone.
  std::vector<Eigen::Vector3d> rays = {Eigen::Vector3d::UnitX()};
  const double half = core::DegToRad(0.5 * o.cone_deg);
  for (double f : {0.5, 1.0}) {
    for (int k = 0; k < 8; ++k) {
      const double az = 2.0 * M_PI * k / 8.0;
      rays.emplace_back(std::cos(f * half), std::sin(f * half) * std::cos(az),
                        std::sin(f * half) * std::sin(az));
    }
  }
  const auto n = static_cast<std::int64_t>(std::floor(trajectory.duration() * o.rate_hz)) + 1;
  core::AtomicFileWriter w(dir + "/mav0/sonar0/data.csv");
  w.stream() << "#timestamp [ns],range [m],valid,true_range [m]\n";
  char buf[128];
  std::size_t written = 0;
  for (std::int64_t k = 0; k < n; ++k) {
    if (InOutage(options.faults, "sonar", static_cast<double>(k) / o.rate_hz)) continue;
    ++written;
    const core::SE3 T = trajectory.Pose(static_cast<double>(k) / o.rate_hz) * T_body_sonar;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& r : rays) {
      Hit hit;
      if (scene.world->Raycast(T.translation, T.rotation * r, o.max_range_m + 0.5, &hit)) {
        nearest = std::min(nearest, hit.t);
      }
    }
    const double noise = rng.Normal(0.0, o.noise_m);
    const double range = nearest + noise;
    const bool valid = std::isfinite(nearest) && range >= o.min_range_m && range <= o.max_range_m;
    std::snprintf(buf, sizeof(buf), "%lld,%.4f,%d,%.4f\n",
                  static_cast<long long>(SampleStamp(options.start_time_ns, k, o.rate_hz)),
                  valid ? range : 0.0, valid ? 1 : 0, std::isfinite(nearest) ? nearest : 0.0);
    w.stream() << buf;
  }
  w.Commit();
  core::WriteFileAtomically(
      dir + "/mav0/sonar0/sensor.yaml",
      "# fieldslam simulate: ultrasonic ranger (beam along sensor x)\nsensor_type: sonar\n" +
          TbsYaml(T_body_sonar) + "rate_hz: " + Num(o.rate_hz) + "\ncone_deg: " + Num(o.cone_deg) +
          "\nmin_range_m: " + Num(o.min_range_m) + "\nmax_range_m: " + Num(o.max_range_m) + "\n");
  summary->sonar_readings = written;
}

}  // namespace fieldslam::sim
