#include "apps/interrupt.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>

namespace fieldslam::apps {
namespace {

std::atomic<int> g_requests{0};
struct sigaction g_previous_int, g_previous_term;

extern "C" void OnInterrupt(int) {
  if (g_requests.fetch_add(1) >= 1) {
    constexpr char kMessage[] = "\nfieldslam: interrupted again: exiting at once\n";
    [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, kMessage, sizeof(kMessage) - 1);
    _exit(kExitInterrupted);
  }
  constexpr char kMessage[] =
      "\nfieldslam: interrupted: finishing what was read and saving it (Ctrl-C again to quit "
      "at once)\n";
  [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, kMessage, sizeof(kMessage) - 1);
}

}  // namespace

InterruptScope::InterruptScope() {
  g_requests = 0;
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

InterruptScope::~InterruptScope() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
}

bool InterruptRequested() { return g_requests.load() > 0; }

}  // namespace fieldslam::apps
