#pragma once
/// Sensor faults the simulator writes into a dataset (`sim.faults`, docs/SIMULATOR.md):
///   outage      no samples of `sensor` in [start_s, start_s + duration_s) (gnss, imu, lidar,
///               camera, sonar);
///   clock_jump  the IMU's stamps from start_s on are shifted by jump_s for the rest of the file
///               (negative: the clock jumps back; the ground truth keeps the true time);
///   multipath   GNSS fixes in the window are offset by a horizontal error that starts at
///               offset_m in a random direction and random-walks by walk_m_per_sqrt_s, the
///               reported accuracy unchanged (the receiver does not know).
/// Times are seconds from the recording's first stamp (sim.start_time_ns). The ground truth is
/// always complete.

#include <cstdint>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/geodesy.hpp"
#include "core/time.hpp"

namespace fieldslam::sim {

struct GnssSimFix;
struct ImuLog;

/// One fault of `sim.faults`.
struct FaultOptions {
  std::string sensor = "gnss";     ///< gnss, imu, lidar, camera or sonar.
  std::string kind = "outage";     ///< outage, clock_jump (imu) or multipath (gnss).
  double start_s = 0.0;            ///< Start, s from the first stamp.
  double duration_s = 0.0;         ///< Length of an outage or multipath window, s.
  double jump_s = 0.0;             ///< clock_jump: shift of the stamps from start_s on, s.
  double offset_m = 3.0;           ///< multipath: horizontal error at the window's start, m.
  double walk_m_per_sqrt_s = 0.5;  ///< multipath: random walk of that error, m/sqrt(s).
  void Visit(core::ConfigVisitor& v);
};

/// Throws kConfig naming `sim.faults[i]` for a fault that does not apply to its sensor.
void CheckFaults(const std::vector<FaultOptions>& faults);

/// True when `sensor` is in an outage at `t_s` seconds from the first stamp.
bool InOutage(const std::vector<FaultOptions>& faults, const std::string& sensor, double t_s);

/// Applies the GNSS outages (fixes removed) and multipath windows (fixes moved, error_enu
/// updated, accuracy unchanged) to `fixes`; `seed` drives the multipath walks.
void ApplyGnssFaults(const std::vector<FaultOptions>& faults, core::Timestamp start_ns,
                     const core::LocalEnuFrame& enu, std::uint64_t seed,
                     std::vector<GnssSimFix>* fixes);

/// Applies the IMU outages (samples removed with their true biases) and clock jumps to `log`.
void ApplyImuFaults(const std::vector<FaultOptions>& faults, core::Timestamp start_ns, ImuLog* log);

}  // namespace fieldslam::sim
