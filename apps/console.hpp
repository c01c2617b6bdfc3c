#pragma once
/// Everything the fieldslam command prints goes through here: log records, results, progress.
///
/// Exit codes of `fieldslam` (also in the README):
///   0 success; 1 unexpected failure; 2 bad command line; 3 config error; 4 bad input data;
///   5 file or folder not found; 6 read/write failure; 7 numerical failure (degenerate input).

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "core/error.hpp"
#include "core/logger.hpp"

namespace fieldslam::apps {

/// Exit codes, one per core::ErrorKind plus usage and unexpected failures.
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,
  kExitUsage = 2,
  kExitConfig = 3,
  kExitInput = 4,
  kExitNotFound = 5,
  kExitIo = 6,
  kExitNumerical = 7,
  kExitInterrupted = 130,  ///< Ctrl-C: the work so far was saved, marked interrupted.
};

/// The exit code for an error kind.
int ExitCodeFor(core::ErrorKind kind);

/// "Exit codes: 0 ok, 1 unexpected failure, ..., 7 numerical failure (degenerate input)." for
/// a command's --help: every code, with `specific` meanings in place of the generic ones.
std::string ExitCodesHelp(const std::map<int, std::string>& specific = {});

/// Prints log records to stderr and results to stdout; owns the verbosity.
class Console {
 public:
  Console();
  /// Minimum level printed (default info; --verbose gives debug, --quiet warnings only).
  void set_level(core::LogLevel level);
  /// A core::Logger that prints through this console (hand it to library components).
  core::LoggerPtr logger() const { return logger_; }
  /// Prints one line of results to stdout.
  void Out(std::string_view line);
  /// Prints one line to stderr at a level (dropped below the verbosity).
  void Log(core::LogLevel level, std::string_view line);
  /// True when stderr is a terminal (progress is drawn as a bar then).
  bool stderr_is_tty() const { return stderr_tty_; }
  /// True when info records are not printed (--quiet): no progress either.
  bool quiet() const;

 private:
  friend class Progress;
  std::shared_ptr<core::Logger> logger_;
  bool stderr_tty_ = false;
};

/// Progress of long work on stderr: a bar with rate and ETA on a terminal, otherwise a plain
/// line every few seconds. Finish() prints the final count and time. Nothing under --quiet.
class Progress {
 public:
  /// `total` = 0 when unknown (no percentage or ETA then). `unit` names the items ("scans").
  Progress(Console& console, std::string label, std::uint64_t total, std::string unit);
  ~Progress();
  /// Records that `done` items are complete (cheap; redraws at most 10 times a second).
  void Update(std::uint64_t done);
  /// Prints the final line; called by the destructor if not called before.
  void Finish();

 private:
  void Draw(bool final_line);
  Console& console_;
  std::string label_;
  std::uint64_t total_;
  std::string unit_;
  std::uint64_t done_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool finished_ = false;
};

}  // namespace fieldslam::apps
