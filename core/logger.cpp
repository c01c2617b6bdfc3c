#include "core/logger.hpp"

namespace fieldslam::core {

const char* ToString(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "debug";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kWarning:
      return "warning";
    case LogLevel::kError:
      return "error";
  }
  return "unknown";
}

namespace {
class DropLogger : public Logger {
 public:
  void Write(LogLevel, std::string_view) override {}
};
}  // namespace

LoggerPtr NullLogger() {
  static const LoggerPtr instance = std::make_shared<DropLogger>();
  return instance;
}

void MemoryLogger::Write(LogLevel level, std::string_view message) {
  std::lock_guard<std::mutex> lock(mutex_);
  records_.push_back({level, std::string(message)});
}

std::vector<MemoryLogger::Record> MemoryLogger::records() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return records_;
}

std::size_t MemoryLogger::Count(LogLevel at_least) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t n = 0;
  for (const auto& r : records_) n += (r.level >= at_least) ? 1 : 0;
  return n;
}

bool MemoryLogger::Contains(std::string_view needle, LogLevel at_least) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& r : records_) {
    if (r.level >= at_least && r.message.find(needle) != std::string::npos) return true;
  }
  return false;
}

}  // namespace fieldslam::core
