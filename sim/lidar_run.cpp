// RunLidar: sweeps in parallel batches, each written by its own worker; indexes in order.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/atomic_file.hpp"
#include "sim/dataset_files.hpp"
#include "sim/faults.hpp"
#include "sim/imu_model.hpp"
#include "sim/lidar_model.hpp"
#include "sim/random.hpp"
#include "sim/sensor_runs.hpp"

namespace fieldslam::sim {

void RunLidar(const std::string& dir, const SimOptions& options, const Scene& scene,
              const Trajectory& trajectory, const GenerateHooks& hooks, DatasetSummary* summary) {
  const LidarOptions& o = options.lidar;
  const LidarModel model(o);
  const core::SE3 T_body_lidar = PoseFromXyzRpyDeg(o.T_body_sensor, "sim.lidar.T_body_sensor");
  const double period = 1.0 / o.rate_hz;
  const auto n =
      static_cast<std::int64_t>(std::floor((trajectory.duration() - period) * o.rate_hz + 1e-9)) +
      1;
  const std::string base = dir + "/mav0/lidar0";
  std::vector<std::pair<std::int64_t, std::string>> index(
      static_cast<std::size_t>(std::max<std::int64_t>(n, 0)));
  std::vector<std::size_t> points(index.size(), 0);
  std::vector<std::array<std::uint32_t, 2>> water(index.size());
  constexpr std::int64_t kBatch = 16;
  if (hooks.progress) hooks.progress("lidar", 0, static_cast<std::uint64_t>(n));
  for (std::int64_t b0 = 0; b0 < n; b0 += kBatch) {
    const std::int64_t b1 = std::min(n, b0 + kBatch);
    tbb::parallel_for(b0, b1, [&](std::int64_t k) {
      if (InOutage(options.faults, "lidar", static_cast<double>(k) / o.rate_hz)) return;
      const core::Timestamp stamp = SampleStamp(options.start_time_ns, k, o.rate_hz);
      const LidarSimScan scan =
          model.Simulate(*scene.world, trajectory, T_body_lidar, static_cast<double>(k) / o.rate_hz,
                         stamp, StreamSeed(NoiseSeed(options), 300, static_cast<std::uint64_t>(k)));
      const std::string name = std::to_string(stamp) + ".pcd";
      core::AtomicFileWriter w(base + "/data/" + name, true);
      const std::string bytes = EncodePcdBinary(scan.points);
      w.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      w.Commit();
      if (options.output.write_point_labels) {
        core::AtomicFileWriter lw(
            dir + "/ground_truth/lidar_labels/" + std::to_string(stamp) + ".label", true);
        std::vector<std::uint32_t> labels(scan.points.size());
        for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = scan.points[i].cls;
        lw.stream().write(reinterpret_cast<const char*>(labels.data()),
                          static_cast<std::streamsize>(labels.size() * sizeof(std::uint32_t)));
        lw.Commit();
      }
      const auto i = static_cast<std::size_t>(k);
      index[i] = {stamp, name};
      points[i] = scan.points.size();
      water[i] = {scan.water_hits, scan.water_returns};
    });
    if (hooks.progress)
      hooks.progress("lidar", static_cast<std::uint64_t>(b1), static_cast<std::uint64_t>(n));
  }
  DropOutageRows(&index);
  WriteFileIndex(base + "/data.csv", index);
  core::WriteFileAtomically(
      base + "/sensor.yaml",
      "# fieldslam simulate: spinning LiDAR; points in the sensor frame at their firing time\n"
      "sensor_type: lidar\n" +
          TbsYaml(T_body_lidar) + "rate_hz: " + Num(o.rate_hz) + "\nrings: " +
          std::to_string(o.rings) + "\nmin_elevation_deg: " + Num(o.min_elevation_deg) +
          "\nmax_elevation_deg: " + Num(o.max_elevation_deg) + "\nazimuth_step_deg: " +
          Num(o.azimuth_step_deg) + "\nmax_range_m: " + Num(o.max_range_m) +
          "\nmin_range_m: " + Num(o.min_range_m) + "\nrange_noise_m: " + Num(o.range_noise_m) +
          "\npoint_fields: [x, y, z, intensity, ring, t]\nt_unit: s_from_scan_stamp\n");
  std::uint64_t hits = 0, returns = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    summary->lidar_points += points[i];
    hits += water[i][0];
    returns += water[i][1];
  }
  summary->lidar_scans = index.size();
  summary->water_return_rate =
      hits > 0 ? static_cast<double>(returns) / static_cast<double>(hits) : 0.0;
}

}  // namespace fieldslam::sim
