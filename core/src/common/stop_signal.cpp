#include "auvlab/common/stop_signal.h"

#include <csignal>

namespace auvlab {
namespace {
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void onStopSignal(int sig) {
  g_stop_signal = sig;
}
}  // namespace

void installStopSignalHandlers() {
  struct sigaction action = {};
  action.sa_handler = onStopSignal;
  // No SA_RESETHAND: a stage is signalled twice when its parent passes a signal on that the stage got
  // as well (Ctrl-C reaches the whole process group; Slurm signals every process of a job).
  action.sa_flags = SA_RESTART;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
}

bool stopRequested() {
  return g_stop_signal != 0;
}

int stopSignal() {
  return g_stop_signal;
}

}  // namespace auvlab
