#include "io/asl_stamps.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "io/asl_csv.hpp"
#include "io/line_reader.hpp"

namespace fieldslam::io {

namespace {

std::string SecondsText(core::Timestamp ns) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3f s", core::ToSeconds(ns));
  return buffer;
}

core::Timestamp Median(std::vector<core::Timestamp> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

constexpr std::size_t kWarnedRows = 3;  // rows of a run of skipped rows that warn each

// Stamps are any int64 a file holds: sums and differences of two of them are taken in 128 bits,
// and a re-basing whose result would not fit an int64 is refused (the row is skipped).
__extension__ typedef __int128 Wide;  // GCC and Clang on 64-bit targets
bool FitsStamp(Wide v) {
  return v >= std::numeric_limits<core::Timestamp>::min() &&
         v <= std::numeric_limits<core::Timestamp>::max();
}

}  // namespace

StampGuard::StampGuard(std::string file, core::LoggerPtr logger)
    : file_(std::move(file)), logger_(logger ? std::move(logger) : core::NullLogger()) {}

bool StampGuard::NeedsNext(core::Timestamp raw_ns) const {
  return last_ && period_ns_ > 0 &&
         Wide{*last_} - (Wide{raw_ns} + offset_ns_) >= core::FromSeconds(kClockJumpMinS);
}

std::optional<core::Timestamp> StampGuard::Check(core::Timestamp raw_ns, std::int64_t line,
                                                 std::optional<core::Timestamp> next_raw_ns) {
  const Wide stamp = Wide{raw_ns} + offset_ns_;
  if (!FitsStamp(stamp)) {
    Skip(raw_ns, line);
    return std::nullopt;
  }
  if (last_ && stamp <= *last_) {
    const Wide next = next_raw_ns ? Wide{*next_raw_ns} + offset_ns_ : 0;
    const bool continues = NeedsNext(raw_ns) && next_raw_ns && next > stamp &&
                           Wide{*next_raw_ns} - raw_ns <= Wide{3} * period_ns_ && next <= *last_;
    const Wide jump = Wide{*last_} - stamp;
    const Wide offset = Wide{offset_ns_} + jump + period_ns_;
    if (!continues || !FitsStamp(offset) || !FitsStamp(Wide{raw_ns} + offset)) {
      Skip(static_cast<core::Timestamp>(stamp), line);
      return std::nullopt;
    }
    // The clock jumped back and runs on: re-base it so the stream continues one period on.
    EndSkipRun();
    offset_ns_ = static_cast<core::Timestamp>(offset);
    ++jumps_;
    logger_->Warn(file_ + ":" + std::to_string(line) + ": the clock jumps back " +
                  SecondsText(static_cast<core::Timestamp>(jump)) + " at stamp " +
                  std::to_string(raw_ns) + " ns (previous " + std::to_string(*last_) +
                  " ns) and runs on from there; the stamps from this " +
                  "row on are re-based by +" + SecondsText(offset_ns_) +
                  " (one sample period after the previous row)");
    last_ = raw_ns + offset_ns_;
    return last_;
  }
  EndSkipRun();
  // An interval past int64 (stamps at both ends of the range) is no sample period.
  if (last_)
    period_ns_ = FitsStamp(stamp - *last_) ? static_cast<core::Timestamp>(stamp - *last_) : 0;
  last_ = static_cast<core::Timestamp>(stamp);
  return last_;
}

void StampGuard::Skip(core::Timestamp stamp_ns, std::int64_t line) {
  ++skipped_;
  if (!last_) last_ = stamp_ns;  // only a stamp past int64 after re-basing gets here first
  if (run_++ == 0) run_first_line_ = line;
  if (run_ > kWarnedRows) return;
  logger_->Warn(
      file_ + ":" + std::to_string(line) + ": " + (stamp_ns == *last_ ? "duplicated" : "backward") +
      " stamp " + std::to_string(stamp_ns) + " ns (previous " + std::to_string(*last_) +
      " ns); row skipped" +
      (run_ == kWarnedRows ? ", and the rows after it until the stamps pass the previous" : ""));
}

void StampGuard::EndSkipRun() {
  if (run_ > kWarnedRows)
    logger_->Warn(file_ + ": " + std::to_string(run_) + " rows from line " +
                  std::to_string(run_first_line_) + " skipped: stamps at or before " +
                  std::to_string(*last_) + " ns");
  run_ = 0;
}

StampStats AnalyzeStamps(const std::vector<core::Timestamp>& stamps) {
  StampStats s;
  s.count = stamps.size();
  std::vector<core::Timestamp> intervals;
  for (std::size_t k = 1; k < stamps.size(); ++k) {
    const Wide d = Wide{stamps[k]} - stamps[k - 1];
    if (d > 0 && FitsStamp(d)) intervals.push_back(static_cast<core::Timestamp>(d));
  }
  const core::Timestamp period = Median(intervals);
  s.period_s = core::ToSeconds(period);
  const auto note = [](StampEvent& e, double size_s, core::Timestamp at, std::size_t index) {
    if (e.count++ == 0 || size_s > e.largest_s) {
      e.largest_s = size_s;
      e.at_ns = at;
      e.index = index;
    }
  };
  for (std::size_t k = 1; k < stamps.size(); ++k) {
    const Wide wide = Wide{stamps[k]} - stamps[k - 1];
    const double d = static_cast<double>(wide);
    if (wide <= 0) {
      note(s.backward, -d * 1e-9, stamps[k - 1], k);
    } else if (period > 0 && d > kGapPeriods * static_cast<double>(period)) {
      note(s.gaps, d * 1e-9, stamps[k - 1], k);
    }
  }
  // Rate changes: block medians of the positive intervals against the previous block's.
  core::Timestamp previous = 0;
  for (std::size_t b = 0; b + kRateBlock <= intervals.size(); b += kRateBlock) {
    const core::Timestamp m = Median(std::vector<core::Timestamp>(
        intervals.begin() + static_cast<std::ptrdiff_t>(b),
        intervals.begin() + static_cast<std::ptrdiff_t>(b + kRateBlock)));
    if (previous == 0) s.first_rate_hz = m > 0 ? 1.0 / core::ToSeconds(m) : 0.0;
    if (previous > 0 &&
        std::abs(static_cast<double>(m - previous)) > kRateChange * static_cast<double>(previous)) {
      // The block's first stamp: positive intervals map to stamps only approximately when
      // there were backward steps, which is enough to name where.
      const std::size_t index = std::min(b + 1, stamps.size() - 1);
      if (s.rate_changes.count++ == 0) {
        s.rate_changes.at_ns = stamps[index];
        s.rate_changes.index = index;
        s.rate_changes.largest_s = core::ToSeconds(m);
      }
    }
    previous = m;
  }
  return s;
}

std::vector<core::Timestamp> ReadCsvStamps(const std::string& path) {
  LineReader reader(path);
  std::vector<core::Timestamp> out;
  std::vector<std::string_view> cells;
  std::string line;
  while (NextRow(reader, 1, "timestamp [ns], ...", cells, line))
    out.push_back(ParseStamp(reader, cells[0]));
  return out;
}

}  // namespace fieldslam::io
