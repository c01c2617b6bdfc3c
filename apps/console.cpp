#include "apps/console.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace fieldslam::apps {

int ExitCodeFor(core::ErrorKind kind) {
  switch (kind) {
    case core::ErrorKind::kInvalidArgument:
      return kExitFailure;
    case core::ErrorKind::kConfig:
      return kExitConfig;
    case core::ErrorKind::kInput:
      return kExitInput;
    case core::ErrorKind::kNotFound:
      return kExitNotFound;
    case core::ErrorKind::kIo:
      return kExitIo;
    case core::ErrorKind::kNumerical:
      return kExitNumerical;
  }
  return kExitFailure;
}

std::string ExitCodesHelp(const std::map<int, std::string>& specific) {
  const std::map<int, std::string> generic = {
      {kExitOk, "ok"},
      {kExitFailure, "unexpected failure"},
      {kExitUsage, "bad command line"},
      {kExitConfig, "config error"},
      {kExitInput, "bad input data"},
      {kExitNotFound, "file or folder not found"},
      {kExitIo, "read/write failure"},
      {kExitNumerical, "numerical failure (degenerate input)"},
      {kExitInterrupted, "interrupted by Ctrl-C (what was done is saved, marked interrupted)"}};
  std::string out = "Exit codes:";
  for (const auto& [code, meaning] : generic) {
    const auto it = specific.find(code);
    out += (code == kExitOk ? " " : ", ") + std::to_string(code) + " " +
           (it == specific.end() ? meaning : it->second);
  }
  return out + ".";
}

namespace {

std::mutex& PrintMutex() {
  static std::mutex m;
  return m;
}

class StderrLogger : public core::Logger {
 public:
  void Write(core::LogLevel level, std::string_view message) override {
    if (level < level_) return;
    std::lock_guard<std::mutex> lock(PrintMutex());
    std::cerr << "fieldslam: " << (level == core::LogLevel::kInfo ? "" : core::ToString(level))
              << (level == core::LogLevel::kInfo ? "" : ": ") << message << "\n";
  }
  core::LogLevel level_ = core::LogLevel::kInfo;
};

std::string FormatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const long total = static_cast<long>(std::lround(s));
  char buf[32];
  if (total >= 3600) {
    std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", total / 3600, (total / 60) % 60, total % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%02ld:%02ld", total / 60, total % 60);
  }
  return buf;
}

}  // namespace

Console::Console()
    : logger_(std::make_shared<StderrLogger>()), stderr_tty_(::isatty(STDERR_FILENO) == 1) {}

void Console::set_level(core::LogLevel level) {
  static_cast<StderrLogger&>(*logger_).level_ = level;
}

bool Console::quiet() const {
  return static_cast<const StderrLogger&>(*logger_).level_ > core::LogLevel::kInfo;
}

void Console::Out(std::string_view line) {
  std::lock_guard<std::mutex> lock(PrintMutex());
  std::cout << line << "\n" << std::flush;
}

void Console::Log(core::LogLevel level, std::string_view line) { logger_->Write(level, line); }

Progress::Progress(Console& console, std::string label, std::uint64_t total, std::string unit)
    : console_(console),
      label_(std::move(label)),
      total_(total),
      unit_(std::move(unit)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { Finish(); }

void Progress::Update(std::uint64_t done) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  if (since < (console_.stderr_is_tty() ? 0.1 : 5.0)) return;
  last_draw_ = now;
  Draw(false);
}

void Progress::Finish() {
  if (finished_) return;
  finished_ = true;
  Draw(true);
}

void Progress::Draw(bool final_line) {
  if (console_.quiet()) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done_) / elapsed : 0.0;
  char stats[160];
  if (total_ > 0) {
    const double frac = std::min(1.0, static_cast<double>(done_) / static_cast<double>(total_));
    const double eta =
        rate > 0 ? static_cast<double>(total_ - std::min(done_, total_)) / rate : NAN;
    std::snprintf(stats, sizeof(stats), "%llu/%llu %s  %.1f/s  %s  ETA %s",
                  static_cast<unsigned long long>(done_), static_cast<unsigned long long>(total_),
                  unit_.c_str(), rate, FormatDuration(elapsed).c_str(),
                  final_line ? "00:00" : FormatDuration(eta).c_str());
    if (console_.stderr_is_tty()) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(frac * kWidth);
      std::string bar = "[" + std::string(static_cast<std::size_t>(filled), '#') +
                        std::string(static_cast<std::size_t>(kWidth - filled), '.') + "]";
      std::lock_guard<std::mutex> lock(PrintMutex());
      std::cerr << "\r" << label_ << " " << bar << " " << static_cast<int>(frac * 100.0) << "% "
                << stats << "\033[K" << (final_line ? "\n" : "") << std::flush;
      return;
    }
  } else {
    std::snprintf(stats, sizeof(stats), "%llu %s  %.1f/s  %s",
                  static_cast<unsigned long long>(done_), unit_.c_str(), rate,
                  FormatDuration(elapsed).c_str());
    if (console_.stderr_is_tty()) {
      std::lock_guard<std::mutex> lock(PrintMutex());
      std::cerr << "\r" << label_ << " " << stats << "\033[K" << (final_line ? "\n" : "")
                << std::flush;
      return;
    }
  }
  std::lock_guard<std::mutex> lock(PrintMutex());
  std::cerr << label_ << ": " << stats << (final_line ? " (done)" : "") << "\n";
}

}  // namespace fieldslam::apps
