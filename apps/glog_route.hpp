#pragma once
/// Ceres reports through glog (e.g. covariance_impl.cc's "Jacobian matrix is rank deficient").
/// The fieldslam command keeps glog off the terminal and out of log files: glog is initialised
/// with no stderr output below FATAL and no log file, and a google::LogSink hands every record
/// to the console's logger at debug level (`-v` prints it) and to the recorders alive, e.g. the
/// run's log, which keeps it in run.log. A FATAL record (a Ceres CHECK failing) still reaches
/// stderr before glog aborts: that is a crash, never a normal run.

#include <cstdint>
#include <functional>
#include <string_view>

#include "core/logger.hpp"

namespace fieldslam::apps {

/// glog set up for the command, for the life of this object (one, made by main.cpp).
class GlogRoute {
 public:
  /// Initialises glog (program name `argv0`) and prints its records through `console` at debug.
  GlogRoute(const char* argv0, core::LoggerPtr console);
  ~GlogRoute();
  GlogRoute(const GlogRoute&) = delete;
  GlogRoute& operator=(const GlogRoute&) = delete;
};

/// While alive, every glog record ("glog warning (file.cc:line): message") is also handed to
/// `keep`, on the thread that logged it (keep must be thread-safe and must not log via glog).
class GlogRecorder {
 public:
  explicit GlogRecorder(std::function<void(std::string_view record)> keep);
  ~GlogRecorder();
  GlogRecorder(const GlogRecorder&) = delete;
  GlogRecorder& operator=(const GlogRecorder&) = delete;

 private:
  std::uint64_t id_;
};

}  // namespace fieldslam::apps
