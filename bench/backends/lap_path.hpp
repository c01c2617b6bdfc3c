#pragma once
// What the global-graph benches share: the wavy lap both drive (radius and height change along
// it, so no two laps' keyframes coincide) and this thread's CPU clock (the machine is shared:
// wall time alone can mislead).
#include <time.h>

#include <cmath>

#include "core/se3.hpp"

namespace fieldslam::bench {

/// The true pose at path length `u` (m) on laps of `lap_m`.
inline core::SE3 LapTruth(double u, double lap_m) {
  const double a = 2.0 * M_PI * u / lap_m;
  const double r = lap_m / (2.0 * M_PI) + 0.8 * std::sin(0.37 * a) + 0.2 * std::sin(5.0 * a);
  const Eigen::Vector3d p(r * std::cos(a), r * std::sin(a),
                          3.0 + 0.6 * std::sin(3.0 * a) + 0.4 * std::sin(0.23 * a));
  const Eigen::Quaterniond q =
      Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(0.04 * std::sin(2.0 * a), Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(0.06 * std::sin(1.3 * a), Eigen::Vector3d::UnitX());
  return core::SE3(q, p);
}

/// CPU time of the calling thread, ms.
inline double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

}  // namespace fieldslam::bench
