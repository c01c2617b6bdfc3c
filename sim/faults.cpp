#include "sim/faults.hpp"

#include <cmath>

#include "core/error.hpp"
#include "sim/gnss_model.hpp"
#include "sim/imu_model.hpp"
#include "sim/random.hpp"

namespace fieldslam::sim {

namespace {

double SecondsFrom(core::Timestamp start_ns, core::Timestamp stamp) {
  return static_cast<double>(stamp - start_ns) * 1e-9;
}

bool InWindow(const FaultOptions& f, double t_s) {
  return t_s >= f.start_s && t_s < f.start_s + f.duration_s;
}

}  // namespace

void FaultOptions::Visit(core::ConfigVisitor& v) {
  v.Field("sensor", sensor,
          core::Spec("", "the sensor the fault hits")
              .Choices({"gnss", "imu", "lidar", "camera", "sonar"}));
  v.Field("kind", kind,
          core::Spec("",
                     "outage: no samples in the window; clock_jump (imu): stamps from start_s "
                     "on shifted by jump_s; multipath (gnss): fixes offset, accuracy unchanged")
              .Choices({"outage", "clock_jump", "multipath"}));
  v.Field("start_s", start_s, core::Spec("s", "start, from the first stamp").Min(0.0));
  v.Field("duration_s", duration_s,
          core::Spec("s", "length of an outage or multipath window").Min(0.0));
  v.Field("jump_s", jump_s,
          core::Spec("s", "clock_jump: shift of the stamps from start_s on (negative: back)"));
  v.Field("offset_m", offset_m,
          core::Spec("m", "multipath: horizontal error at the window's start").Min(0.0));
  v.Field("walk_m_per_sqrt_s", walk_m_per_sqrt_s,
          core::Spec("m/sqrt(s)", "multipath: random walk of that error per axis").Min(0.0));
}

void CheckFaults(const std::vector<FaultOptions>& faults) {
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const FaultOptions& f = faults[i];
    const bool ok = f.kind == "outage" || (f.kind == "clock_jump" && f.sensor == "imu") ||
                    (f.kind == "multipath" && f.sensor == "gnss");
    if (ok) continue;
    core::ErrorLocation loc;
    loc.key = "sim.faults[" + std::to_string(i) + "]";
    throw core::Error(core::ErrorKind::kConfig, loc,
                      "kind " + f.kind + " does not apply to sensor " + f.sensor +
                          " (clock_jump: imu; multipath: gnss; outage: any)");
  }
}

bool InOutage(const std::vector<FaultOptions>& faults, const std::string& sensor, double t_s) {
  for (const FaultOptions& f : faults)
    if (f.kind == "outage" && f.sensor == sensor && InWindow(f, t_s)) return true;
  return false;
}

void ApplyGnssFaults(const std::vector<FaultOptions>& faults, core::Timestamp start_ns,
                     const core::LocalEnuFrame& enu, std::uint64_t seed,
                     std::vector<GnssSimFix>* fixes) {
  std::vector<GnssSimFix> kept;
  kept.reserve(fixes->size());
  for (const GnssSimFix& f : *fixes)
    if (!InOutage(faults, "gnss", SecondsFrom(start_ns, f.fix.stamp_ns))) kept.push_back(f);
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const FaultOptions& m = faults[i];
    if (m.kind != "multipath" || m.sensor != "gnss") continue;
    Rng rng(StreamSeed(seed, 410, i));
    const double dir = rng.Uniform(0.0, 2.0 * M_PI);
    Eigen::Vector3d offset(m.offset_m * std::cos(dir), m.offset_m * std::sin(dir), 0.0);
    double last_t = m.start_s;
    for (GnssSimFix& f : kept) {
      const double t = SecondsFrom(start_ns, f.fix.stamp_ns);
      if (!InWindow(m, t)) continue;
      const double step = m.walk_m_per_sqrt_s * std::sqrt(std::max(0.0, t - last_t));
      offset += Eigen::Vector3d(step * rng.Normal(), step * rng.Normal(), 0.0);
      last_t = t;
      f.error_enu += offset;
      const core::Geodetic g = enu.ToGeodetic(f.true_enu + f.error_enu);
      f.fix.latitude_deg = g.latitude_deg;
      f.fix.longitude_deg = g.longitude_deg;
      f.fix.altitude_m = g.altitude_m;
    }
  }
  *fixes = std::move(kept);
}

void ApplyImuFaults(const std::vector<FaultOptions>& faults, core::Timestamp start_ns,
                    ImuLog* log) {
  ImuLog out;
  for (std::size_t k = 0; k < log->samples.size(); ++k) {
    core::ImuSample s = log->samples[k];
    const double t = SecondsFrom(start_ns, s.stamp_ns);
    if (InOutage(faults, "imu", t)) continue;
    for (const FaultOptions& f : faults)
      if (f.kind == "clock_jump" && f.sensor == "imu" && t >= f.start_s)
        s.stamp_ns += core::FromSeconds(f.jump_s);
    out.samples.push_back(s);
    if (k < log->gyro_bias.size()) out.gyro_bias.push_back(log->gyro_bias[k]);
    if (k < log->accel_bias.size()) out.accel_bias.push_back(log->accel_bias[k]);
  }
  *log = std::move(out);
}

}  // namespace fieldslam::sim
