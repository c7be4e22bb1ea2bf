#include "auvlab/common/stop_signal.h"

#include <pthread.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>

namespace auvlab {
namespace {
std::atomic<int> g_stop_signal{0};  // lock-free, so the handler below may store to it
std::atomic<bool> g_stops_at_safe_point{false};

extern "C" void onStopSignal(int sig) {
  g_stop_signal.store(sig);
}

/// Whether SIGHUP was ignored when the process started (`nohup`): then it stays ignored, since a
/// blocked signal is queued even when ignored, and the signal thread would take it as a stop.
bool hangupIgnoredAtStart() {
  static const bool ignored = [] {
    struct sigaction old = {};
    return sigaction(SIGHUP, nullptr, &old) == 0 && old.sa_handler == SIG_IGN;
  }();
  return ignored;
}

sigset_t stopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  if (!hangupIgnoredAtStart()) sigaddset(&set, SIGHUP);
  return set;
}

/// A process that spawnLogged started (the parent put its pid in kStopWithParentVariable) gets SIGTERM
/// when that parent ends in any way, so that no cell or stage outlives a parent killed outright
/// (SIGKILL, SIGQUIT, SIGPIPE of a closed output) and holds its directory against the rerun. The pid
/// must be the parent's: a process that only inherited the variable keeps its own parent's fate. A
/// parent that ended before the first check is missed (the process then runs on, as without this).
void stopWithParent() {
  const char* named = std::getenv(kStopWithParentVariable);
  if (named == nullptr || std::to_string(::getppid()) != named) return;
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (std::to_string(::getppid()) != named) ::kill(::getpid(), SIGTERM);  // it ended just before the prctl
}

/// The signal's default action (the process ends by it), as it would be without the signal thread.
[[noreturn]] void endBySignal(int sig) {
  std::signal(sig, SIG_DFL);
  sigset_t one;
  sigemptyset(&one);
  sigaddset(&one, sig);
  pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
  std::raise(sig);
  std::_Exit(128 + sig);  // not reached
}

void watchStopSignals(sigset_t set) {
  for (;;) {
    int sig = 0;
    if (sigwait(&set, &sig) != 0) continue;
    if (!g_stops_at_safe_point.load()) endBySignal(sig);
    g_stop_signal.store(sig);
  }
}
}  // namespace

void takeStopSignalsOnOwnThread() {
  static std::once_flag once;
  std::call_once(once, [] {
    const sigset_t set = stopSignals();
    pthread_sigmask(SIG_BLOCK, &set, nullptr);  // inherited by every thread started from here on
    std::thread(watchStopSignals, set).detach();
  });
}

void installStopSignalHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    // For threads started before takeStopSignalsOnOwnThread() (none in `auvlab`; a library user's),
    // which may still take the signal. No SA_RESETHAND: a stage is signalled twice when its parent
    // passes a signal on that the stage got as well (Ctrl-C reaches the whole process group; Slurm
    // signals every process of a job).
    struct sigaction action = {};
    action.sa_handler = onStopSignal;
    action.sa_flags = SA_RESTART;
    sigemptyset(&action.sa_mask);
    sigaction(SIGTERM, &action, nullptr);
    sigaction(SIGINT, &action, nullptr);
    if (!hangupIgnoredAtStart()) sigaction(SIGHUP, &action, nullptr);
    g_stops_at_safe_point.store(true);
    stopWithParent();  // after the stop handling, so that the parent's end is a stop request
  });
  takeStopSignalsOnOwnThread();
}

bool stopRequested() {
  return g_stop_signal.load() != 0;
}

int stopSignal() {
  return g_stop_signal.load();
}

}  // namespace auvlab
