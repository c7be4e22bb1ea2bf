#include "auvlab/common/process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "auvlab/common/error.h"
#include "auvlab/common/stop_signal.h"

extern char** environ;

namespace auvlab {
namespace {
/// Spawn attributes that start the child with no signal blocked: the stop signals are blocked in this
/// process (stop_signal.h), and a blocked mask is inherited across exec.
class UnblockedSignals {
 public:
  UnblockedSignals() {
    posix_spawnattr_init(&attr_);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr_, &none);
    posix_spawnattr_setflags(&attr_, POSIX_SPAWN_SETSIGMASK);
  }
  ~UnblockedSignals() { posix_spawnattr_destroy(&attr_); }
  UnblockedSignals(const UnblockedSignals&) = delete;
  UnblockedSignals& operator=(const UnblockedSignals&) = delete;
  const posix_spawnattr_t* get() const { return &attr_; }

 private:
  posix_spawnattr_t attr_;
};

std::vector<char*> cArgv(const std::vector<std::string>& argv) {
  std::vector<char*> out;
  out.reserve(argv.size() + 1);
  for (const auto& a : argv) out.push_back(const_cast<char*>(a.c_str()));
  out.push_back(nullptr);
  return out;
}

/// Reads both pipes until both close (poll, so neither can fill up and stall the child).
void drain(int out_fd, int err_fd, std::string& out, std::string& err) {
  pollfd fds[2] = {{out_fd, POLLIN, 0}, {err_fd, POLLIN, 0}};
  std::string* sinks[2] = {&out, &err};
  int open = 2;
  char buf[4096];
  while (open > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = ::read(fds[k].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[k]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[k].fd);
        fds[k].fd = -1;
        --open;
      }
    }
  }
}

/// This process's environment plus `env` ("NAME=value" each, replacing the same names).
std::vector<std::string> environmentWith(const std::vector<std::string>& env) {
  std::vector<std::string> merged = env;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    const std::string name = entry.substr(0, entry.find('=') + 1);
    if (std::none_of(env.begin(), env.end(), [&](const std::string& v) { return v.rfind(name, 0) == 0; }))
      merged.push_back(entry);
  }
  return merged;
}

/// The child's wait status, waiting through interruptions by signals.
int waitChild(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}
}  // namespace

std::string selfExecutable() {
  return std::filesystem::read_symlink("/proc/self/exe").string();
}

pid_t spawnLogged(const std::vector<std::string>& argv, const std::string& log) {
  std::vector<char*> args = cArgv(argv);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  // The child stops (SIGTERM) when this process ends, however it ends (stop_signal.h).
  const std::vector<std::string> env =
      environmentWith({std::string(kStopWithParentVariable) + "=" + std::to_string(::getpid())});
  std::vector<char*> envp = cArgv(env);
  pid_t pid = 0;
  const UnblockedSignals attr;
  const int rc = posix_spawn(&pid, args[0], &actions, attr.get(), args.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  return pid;
}

int exitCode(int wait_status) {
  return WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
}

int waitForwardingStop(pid_t pid) {
  bool forwarded = false;
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return exitCode(status);
    if (r < 0 && errno != EINTR) return kExitInternalError;
    if (stopRequested() && !forwarded) {
      ::kill(pid, stopSignal());
      forwarded = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

int runSelfLogged(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> argv{selfExecutable()};
  argv.insert(argv.end(), args.begin(), args.end());
  return waitForwardingStop(spawnLogged(argv, log));
}

CommandResult runCommand(const std::vector<std::string>& argv) {
  CommandResult result;
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) return result;
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return result;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  std::vector<char*> args = cArgv(argv);
  pid_t pid = 0;
  const UnblockedSignals attr;
  const int rc = posix_spawnp(&pid, args[0], &actions, attr.get(), args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (rc != 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    result.err = "cannot start " + argv[0] + ": " + std::strerror(rc);
    return result;
  }
  drain(out_pipe[0], err_pipe[0], result.out, result.err);
  const int status = waitChild(pid);
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  return result;
}

int runAttached(const std::vector<std::string>& argv, const std::vector<std::string>& env) {
  const std::vector<std::string> merged = environmentWith(env);
  std::vector<char*> args = cArgv(argv);
  std::vector<char*> envp = cArgv(merged);
  const UnblockedSignals attr;
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], nullptr, attr.get(), args.data(), envp.data());
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  return exitCode(waitChild(pid));
}

std::string shellQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace auvlab
