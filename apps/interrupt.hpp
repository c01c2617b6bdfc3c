#pragma once
/// Ctrl-C for long commands (`run`, `simulate`, `demo`): the first SIGINT (or SIGTERM) asks the
/// command to stop reading and to finish what it has, the second ends the process at once
/// (exit 130). Only the CLI installs it; the library never handles signals.

#include <stdexcept>
#include <string>

#include "apps/console.hpp"

namespace fieldslam::apps {

/// Installs the handler for its lifetime (the previous handlers come back after).
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
};

/// True once the first Ctrl-C arrived.
bool InterruptRequested();

/// Thrown after a command saved what it had when interrupted; main.cpp exits
/// kExitInterrupted (130 = 128 + SIGINT, as shells report it) with it.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace fieldslam::apps
