#include "apps/glog_route.hpp"

#include <glog/logging.h>

#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace fieldslam::apps {
namespace {

const char* SeverityName(google::LogSeverity severity) {
  switch (severity) {
    case google::GLOG_INFO:
      return "info";
    case google::GLOG_WARNING:
      return "warning";
    case google::GLOG_ERROR:
      return "error";
    default:
      return "fatal";
  }
}

/// The one sink: glog calls send() under its own lock, on the logging thread.
class Sink : public google::LogSink {
 public:
  void send(google::LogSeverity severity, const char* /*full_filename*/, const char* base_filename,
            int line, const google::LogMessageTime& /*time*/, const char* message,
            size_t message_len) override {
    const std::string record = std::string("glog ") + SeverityName(severity) + " (" +
                               base_filename + ":" + std::to_string(line) +
                               "): " + std::string(message, message_len);
    core::LoggerPtr console;
    std::vector<std::function<void(std::string_view)>> recorders;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      console = console_;
      for (const auto& [id, keep] : recorders_) recorders.push_back(keep);
    }
    if (console) console->Write(core::LogLevel::kDebug, record);
    for (const auto& keep : recorders) keep(record);
  }

  void SetConsole(core::LoggerPtr console) {
    std::lock_guard<std::mutex> lock(mutex_);
    console_ = std::move(console);
  }
  std::uint64_t AddRecorder(std::function<void(std::string_view)> keep) {
    std::lock_guard<std::mutex> lock(mutex_);
    recorders_.emplace(next_id_, std::move(keep));
    return next_id_++;
  }
  void RemoveRecorder(std::uint64_t id) {
    std::lock_guard<std::mutex> lock(mutex_);
    recorders_.erase(id);
  }

 private:
  std::mutex mutex_;
  core::LoggerPtr console_;
  std::map<std::uint64_t, std::function<void(std::string_view)>> recorders_;
  std::uint64_t next_id_ = 0;
};

/// Never destroyed: a library may still log while static objects are torn down.
Sink& TheSink() {
  static Sink* sink = new Sink;
  return *sink;
}

}  // namespace

GlogRoute::GlogRoute(const char* argv0, core::LoggerPtr console) {
  FLAGS_logtostderr = false;
  FLAGS_alsologtostderr = false;
  FLAGS_logtostdout = false;
  FLAGS_stderrthreshold = google::GLOG_FATAL;
  FLAGS_minloglevel = google::GLOG_INFO;
  if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging(argv0);
  // An empty base name turns a severity's log file off (glog would write /tmp/<prog>.INFO...).
  for (const google::LogSeverity s :
       {google::GLOG_INFO, google::GLOG_WARNING, google::GLOG_ERROR, google::GLOG_FATAL})
    google::SetLogDestination(s, "");
  TheSink().SetConsole(std::move(console));
  google::AddLogSink(&TheSink());
}

GlogRoute::~GlogRoute() {
  google::RemoveLogSink(&TheSink());
  TheSink().SetConsole(nullptr);
}

GlogRecorder::GlogRecorder(std::function<void(std::string_view record)> keep)
    : id_(TheSink().AddRecorder(std::move(keep))) {}

GlogRecorder::~GlogRecorder() { TheSink().RemoveRecorder(id_); }

}  // namespace fieldslam::apps
