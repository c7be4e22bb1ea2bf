#pragma once
// Child processes, as the experiment backends start them: this binary again (a cell, a stage) with its
// output appended to a log, short external commands (sbatch, squeue) whose output is read, and a tool
// that writes to the terminal (the report script).
//
// Thread safety: each call is independent; call from the thread that reaps the children.

#include <sys/types.h>

#include <string>
#include <vector>

namespace auvlab {

/// The absolute path of the running executable (/proc/self/exe).
std::string selfExecutable();

/// Starts argv[0] (a path) with stdout and stderr appended to `log`; throws when it cannot start. The
/// child, when it is auvlab, stops at its next safe point once this process ends (stop_signal.h).
pid_t spawnLogged(const std::vector<std::string>& argv, const std::string& log);

/// A wait status as an exit code: the child's own, or 128 + the signal that ended it.
int exitCode(int wait_status);

/// Waits for a child; a stop signal arriving meanwhile (stop_signal.h) is passed on to it, once.
/// Returns exitCode() of its status, or kExitInternalError when it cannot be waited for.
int waitForwardingStop(pid_t pid);

/// This binary again with `args` (selfExecutable(), then args), its output appended to `log`, waited
/// for with waitForwardingStop(): the exit code.
int runSelfLogged(const std::vector<std::string>& args, const std::string& log);

struct CommandResult {
  int exit_code = -1;  // -1: could not start (not on PATH) or killed by a signal
  std::string out;     // stdout
  std::string err;     // stderr
};

/// Runs argv[0] (looked up on PATH) to completion and returns its exit code and output.
CommandResult runCommand(const std::vector<std::string>& argv);

/// Runs argv[0] (looked up on PATH) to completion with this process's stdout and stderr and its
/// environment plus `env` ("NAME=value" each, replacing the same names); returns its exit code, or
/// 128 + the signal that ended it; throws when it cannot start.
int runAttached(const std::vector<std::string>& argv, const std::vector<std::string>& env = {});

/// `text` quoted for a POSIX shell: 'text' with each ' written as '\''.
std::string shellQuote(const std::string& text);

}  // namespace auvlab
