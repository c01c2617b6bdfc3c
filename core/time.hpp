#pragma once
/// Time stamps: int64 nanoseconds everywhere outside computations.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>

namespace fieldslam::core {

/// A point in time, nanoseconds since the dataset's epoch (Unix time for EuRoC, sequence start
/// for KITTI).
using Timestamp = std::int64_t;

/// Nanoseconds per second.
inline constexpr std::int64_t kNanosPerSecond = 1'000'000'000;

/// Seconds (double, for computations) of a stamp or a duration in nanoseconds.
inline double ToSeconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

/// Nanoseconds of a time in seconds, rounded to the nearest nanosecond. Values that are not
/// finite or do not fit in int64 give std::numeric_limits<int64_t>::min() (check with
/// IsValidStamp).
inline std::int64_t FromSeconds(double s) {
  const double ns = std::round(s * 1e9);
  if (!std::isfinite(ns) || ns >= 9.2e18 || ns <= -9.2e18) {
    return std::numeric_limits<std::int64_t>::min();
  }
  return static_cast<std::int64_t>(ns);
}

/// A stamp as seconds with millisecond digits ("1700000012.345"), for log messages.
inline std::string FormatSeconds(Timestamp ns) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", ToSeconds(ns));
  return buf;
}

/// True unless the stamp is the invalid marker of FromSeconds.
inline bool IsValidStamp(Timestamp t) { return t != std::numeric_limits<std::int64_t>::min(); }

}  // namespace fieldslam::core
