#include "app/stop_signal.h"

#include <atomic>
#include <csignal>

namespace breathcam::app {

namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop(int) {
  g_stop = 1;
}
}  // namespace

void catch_stop_signals() {
  static std::atomic<bool> installed{false};
  if (installed.exchange(true)) return;
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
}

bool stop_requested() {
  return g_stop != 0;
}

}  // namespace breathcam::app
