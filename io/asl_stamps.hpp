#pragma once
/// The stamps of one ASL-style sensor file (EuRoC imu0/data.csv and the like): the clock-fault
/// policy the IMU reader applies as it reads, and the statistics `fieldslam dataset info` reports.
///
/// StampGuard, per file, in row order (the stream it lets through is strictly increasing):
///   - a row at or before the last accepted stamp by less than kClockJumpMinS (a duplicate, two
///     rows swapped) is skipped; the first three rows of such a run warn naming file:line and
///     the stamp, and a longer run ends with one warning giving its length;
///   - a row more than kClockJumpMinS behind, whose next row follows it by about one sample
///     period and is still behind, is a clock that jumped back: one warning naming file:line,
///     the stamp and the size of the jump, and the stamps from that row on are re-based by the
///     jump plus one period (the rows keep their spacing, so the stream continues where it was);
///   - a row that far behind whose next row is past the last accepted stamp is one bad row:
///     skipped as above.
/// StampStats summarizes a sequence of stamps: the nominal period (median interval), the gaps
/// (intervals longer than kGapPeriods periods), the backward steps, and the rate changes
/// (consecutive blocks of kRateBlock intervals whose median periods differ by more than
/// kRateChange).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/logger.hpp"
#include "core/time.hpp"

namespace fieldslam::io {

/// Backward steps at least this long may be a clock jump (shorter: out-of-order rows), s.
inline constexpr double kClockJumpMinS = 0.1;

/// Applies the policy above to the stamps of one file.
class StampGuard {
 public:
  /// `file` names the file in warnings; `logger` receives them.
  StampGuard(std::string file, core::LoggerPtr logger);

  /// True when the row at `raw_ns` goes back far enough that the next row decides (pass its raw
  /// stamp to Check).
  bool NeedsNext(core::Timestamp raw_ns) const;

  /// The stamp to use for the row read at `line` (re-based), or nullopt to skip it. `next_raw_ns`
  /// is the next row's raw stamp when NeedsNext asked for it (nullopt at the end of the file).
  std::optional<core::Timestamp> Check(core::Timestamp raw_ns, std::int64_t line,
                                       std::optional<core::Timestamp> next_raw_ns = std::nullopt);

  /// Rows skipped so far.
  std::size_t skipped() const { return skipped_; }
  /// Clock jumps re-based so far.
  int jumps() const { return jumps_; }
  /// What is added to the raw stamps now, ns.
  core::Timestamp offset_ns() const { return offset_ns_; }

 private:
  void Skip(core::Timestamp stamp_ns, std::int64_t line);
  void EndSkipRun();

  std::string file_;
  core::LoggerPtr logger_;
  std::optional<core::Timestamp> last_;
  core::Timestamp period_ns_ = 0;  // the last accepted interval
  core::Timestamp offset_ns_ = 0;
  std::size_t skipped_ = 0;
  std::size_t run_ = 0;  // rows skipped in the current run
  std::int64_t run_first_line_ = 0;
  int jumps_ = 0;
};

/// The largest or first instance of one kind of stamp fault.
struct StampEvent {
  std::size_t count = 0;      ///< How many.
  double largest_s = 0.0;     ///< Size of the largest (gap length, backward step), s.
  core::Timestamp at_ns = 0;  ///< Stamp where the largest starts (the row before it), ns.
  std::size_t index = 0;      ///< Index of the row after it in the sequence (0-based).
};

/// Statistics of a sequence of stamps in row order.
struct StampStats {
  std::size_t count = 0;       ///< Stamps.
  double period_s = 0.0;       ///< Median positive interval, s.
  StampEvent gaps;             ///< Intervals longer than kGapPeriods periods.
  StampEvent backward;         ///< Stamps at or before the previous one (jumps, duplicates).
  StampEvent rate_changes;     ///< Block-median period changes; largest_s = the new period.
  double first_rate_hz = 0.0;  ///< Rate of the first block, Hz.
};

/// Intervals longer than this many periods are gaps.
inline constexpr double kGapPeriods = 3.0;
/// Intervals per block of the rate-change test.
inline constexpr std::size_t kRateBlock = 50;
/// Relative change of the block-median period that counts as a rate change.
inline constexpr double kRateChange = 0.2;

/// The statistics of `stamps` (row order, as read).
StampStats AnalyzeStamps(const std::vector<core::Timestamp>& stamps);

/// The first-column stamps of an ASL-style csv in row order (headers and blank lines skipped);
/// throws kInput naming file:line for a stamp that is not an integer, kNotFound/kIo as
/// LineReader does.
std::vector<core::Timestamp> ReadCsvStamps(const std::string& path);

}  // namespace fieldslam::io
