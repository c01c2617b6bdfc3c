#include "sim/dataset_files.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/atomic_file.hpp"
#include "core/strings.hpp"
#include "sim/dataset.hpp"
#include "sim/world.hpp"

namespace fieldslam::sim {

std::string Num(double v) { return core::FormatDouble(v); }

std::string TbsYaml(const core::SE3& T) {
  const Eigen::Matrix4d m = T.Matrix();
  std::string out = "T_BS:\n  cols: 4\n  rows: 4\n  data: [";
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      out += Num(std::abs(m(r, c)) < 1e-15 ? 0.0 : m(r, c));
      if (r != 3 || c != 3) out += ", ";
    }
  }
  return out + "]\n";
}

void WriteImu(const std::string& dir, const ImuOptions& o, const ImuLog& log) {
  core::AtomicFileWriter w(dir + "/mav0/imu0/data.csv");
  auto& s = w.stream();
  s << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
       "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  char buf[256];
  for (const auto& m : log.samples) {
    std::snprintf(buf, sizeof(buf), "%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                  static_cast<long long>(m.stamp_ns), m.gyro.x(), m.gyro.y(), m.gyro.z(),
                  m.accel.x(), m.accel.y(), m.accel.z());
    s << buf;
  }
  w.Commit();
  core::WriteFileAtomically(
      dir + "/mav0/imu0/sensor.yaml",
      "# fieldslam simulate: IMU (body frame = IMU frame)\nsensor_type: imu\n"
      "comment: simulated consumer MEMS IMU\n" +
          TbsYaml(core::SE3::Identity()) + "rate_hz: " + Num(o.rate_hz) + "\n" +
          "gyroscope_noise_density: " + Num(o.gyroscope_noise_density) + "\n" +
          "gyroscope_random_walk: " + Num(o.gyroscope_random_walk) + "\n" +
          "accelerometer_noise_density: " + Num(o.accelerometer_noise_density) + "\n" +
          "accelerometer_random_walk: " + Num(o.accelerometer_random_walk) + "\n");
}

void WriteGnss(const std::string& dir, const GnssOptions& o, const std::vector<GnssSimFix>& fixes) {
  core::AtomicFileWriter w(dir + "/mav0/gnss0/data.csv");
  auto& s = w.stream();
  s << "#timestamp [ns],latitude [deg],longitude [deg],altitude [m],horizontal_accuracy [m],"
       "vertical_accuracy [m],num_satellites\n";
  char buf[256];
  for (const auto& f : fixes) {
    std::snprintf(buf, sizeof(buf), "%lld,%.10f,%.10f,%.4f,%.4f,%.4f,%d\n",
                  static_cast<long long>(f.fix.stamp_ns), f.fix.latitude_deg, f.fix.longitude_deg,
                  f.fix.altitude_m, f.fix.horizontal_accuracy_m, f.fix.vertical_accuracy_m,
                  f.fix.num_satellites);
    s << buf;
  }
  w.Commit();
  const Eigen::Vector3d lever =
      o.lever_arm_m.size() == 3
          ? Eigen::Vector3d(o.lever_arm_m[0], o.lever_arm_m[1], o.lever_arm_m[2])
          : Eigen::Vector3d::Zero();
  core::WriteFileAtomically(
      dir + "/mav0/gnss0/sensor.yaml",
      "# fieldslam simulate: GNSS antenna (T_BS translation = lever arm)\nsensor_type: gnss\n" +
          TbsYaml(core::SE3(Eigen::Quaterniond::Identity(), lever)) + "rate_hz: " + Num(o.rate_hz) +
          "\nhorizontal_accuracy_meaning: 1-sigma per horizontal axis\n");
}

std::size_t WriteGroundTruth(const std::string& dir, const SimOptions& options,
                             const Trajectory& trajectory, const ImuLog& imu, const Scene& scene,
                             const core::LocalEnuFrame& enu) {
  const double rate = options.output.groundtruth_rate_hz;
  const auto n = static_cast<std::int64_t>(std::floor(trajectory.duration() * rate)) + 1;
  core::AtomicFileWriter tum(dir + "/groundtruth.tum");
  core::AtomicFileWriter euroc(dir + "/mav0/state_groundtruth_estimate0/data.csv");
  euroc.stream() << "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
                    "q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], "
                    "v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], "
                    "b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
                    "b_a_RS_S_z [m s^-2]\n";
  tum.stream() << "# timestamp tx ty tz qx qy qz qw (body = imu0 in the ENU world)\n";
  char buf[512];
  for (std::int64_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / rate;
    const core::Timestamp ns = SampleStamp(options.start_time_ns, k, rate);
    const MotionState s = trajectory.Evaluate(t);
    const Eigen::Vector3d& p = s.T_world_body.translation;
    Eigen::Quaterniond q = s.T_world_body.rotation;
    if (q.w() < 0) q.coeffs() *= -1.0;
    Eigen::Vector3d bg = Eigen::Vector3d::Zero(), ba = Eigen::Vector3d::Zero();
    if (!imu.samples.empty()) {
      const auto i = static_cast<std::size_t>(
          std::clamp<long long>(std::llround(t * options.imu.rate_hz), 0,
                                static_cast<long long>(imu.samples.size()) - 1));
      bg = imu.gyro_bias[i];
      ba = imu.accel_bias[i];
    }
    std::snprintf(buf, sizeof(buf), " %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", p.x(), p.y(), p.z(),
                  q.x(), q.y(), q.z(), q.w());
    tum.stream() << StampSeconds(ns) << buf;
    std::snprintf(buf, sizeof(buf),
                  "%lld,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f,%.6f,%.6f,%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,"
                  "%.9g\n",
                  static_cast<long long>(ns), p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z(),
                  s.v_world.x(), s.v_world.y(), s.v_world.z(), bg.x(), bg.y(), bg.z(), ba.x(),
                  ba.y(), ba.z());
    euroc.stream() << buf;
  }
  tum.Commit();
  euroc.Commit();
  std::string classes = "id,name\n";
  for (int c = 0; c < kNumClasses; ++c) classes += std::to_string(c) + "," + ClassName(c) + "\n";
  core::WriteFileAtomically(dir + "/ground_truth/classes.csv", classes);
  core::WriteFileAtomically(
      dir + "/ground_truth/world.yaml",
      "# fieldslam simulate: world frame = ENU at the origin below, z up, metres\nworld: " +
          options.world + "\nseed: " + std::to_string(options.seed) +
          "\nnoise_seed: " + std::to_string(NoiseSeed(options)) +
          "\norigin:\n  latitude_deg: " + Fixed(enu.origin().latitude_deg, 9) +
          "\n  longitude_deg: " + Fixed(enu.origin().longitude_deg, 9) +
          "\n  altitude_m: " + Fixed(enu.origin().altitude_m, 4) +
          "\nbody_frame: imu0\ngravity_mps2: " + Num(options.imu.gravity_mps2) + "\n");
  for (const auto& layer : scene.layers) {
    core::WriteFileAtomically(dir + "/ground_truth/" + layer.relative_path, layer.content);
  }
  return static_cast<std::size_t>(n);
}

void WriteFileIndex(const std::string& path,
                    const std::vector<std::pair<std::int64_t, std::string>>& rows) {
  core::AtomicFileWriter w(path);
  w.stream() << "#timestamp [ns],filename\n";
  for (const auto& [ns, name] : rows) w.stream() << ns << "," << name << "\n";
  w.Commit();
}

void DropOutageRows(std::vector<std::pair<std::int64_t, std::string>>* rows) {
  rows->erase(std::remove_if(rows->begin(), rows->end(),
                             [](const auto& row) { return row.second.empty(); }),
              rows->end());
}

}  // namespace fieldslam::sim
