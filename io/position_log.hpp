#pragma once
/// A log of positions already in a local metric frame (a GPS track converted by a third
/// party, total-station or motion-capture positions): CSV with a header naming at least the
/// time (`time`, `t` or `timestamp`, seconds) and `x`, `y`, `z` (m) columns, optionally
/// `sigma` / `accuracy` (1-sigma, m). Comma, semicolon, tab or space separated; `#` comments.
/// Yields GnssFix values with `local = true`. Rows with missing or non-numeric fields throw
/// core::Error kInput naming file and line; non-increasing stamps are skipped with a warning.

#include <string>
#include <vector>

#include "core/logger.hpp"
#include "core/measurements.hpp"

namespace fieldslam::io {

/// Reads a position log. `time_shift_s` is added to every stamp (clock re-basing), s.
std::vector<core::GnssFix> ReadPositionLog(const std::string& path, double time_shift_s = 0.0,
                                           const core::LoggerPtr& logger = core::NullLogger());

}  // namespace fieldslam::io
