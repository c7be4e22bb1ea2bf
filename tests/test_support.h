#pragma once
// Helpers shared by the test suites: paths to the source tree and small scenes written on the fly.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "auvlab/common/error.h"

namespace auvlab::test {

inline std::string sourcePath(const std::string& relative) {
  return std::string(AUVLAB_SOURCE_DIR) + "/" + relative;
}
inline std::string binaryPath(const std::string& relative) {
  return std::string(AUVLAB_BINARY_DIR) + "/" + relative;
}

/// The message of the ConfigError `f` throws ("" when it throws none).
inline std::string configErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

/// A fresh temporary directory for one test.
inline std::filesystem::path tempDir(const std::string& name) {
  auto dir =
      std::filesystem::temp_directory_path() / ("auvlab-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string writeFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

/// A scene file at `path` that includes scenes/learning_basic.yaml with its own step limit, written anew
/// by each call: a scene to edit between runs (a test of what an edited scene file does to a run).
inline std::string writeStepLimitedScene(const std::filesystem::path& path, int max_steps) {
  return writeFile(path, "include: " + sourcePath("scenes/learning_basic.yaml") +
                             "\nepisode:\n  max_steps: " + std::to_string(max_steps) + "\n");
}

/// Runs the built `auvlab` with `args`; returns its exit code and its merged stdout and stderr.
inline std::pair<int, std::string> runAuvlab(const std::string& args) {
  FILE* p = popen((binaryPath("bin/auvlab") + " " + args + " 2>&1").c_str(), "r");
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  return {WEXITSTATUS(pclose(p)), out};
}

/// Starts the built `auvlab` with `args` in the background, output to `log`; returns its pid.
inline pid_t startAuvlab(const std::string& args, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string cmd = "exec " + binaryPath("bin/auvlab") + " " + args + " > " + log + " 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

/// A wait status as an exit code, -signal when a signal ended the process.
inline int exitCodeOf(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

/// Waits for a child started by startAuvlab; returns its exit code (as exitCodeOf).
inline int waitExit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return exitCodeOf(status);
}

/// Sends `sig` to a child started by startAuvlab every `period_us` until it ends; returns as waitExit.
inline int signalUntilExit(pid_t pid, int sig, int period_us) {
  for (;;) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return exitCodeOf(status);
    ::kill(pid, sig);
    ::usleep(static_cast<useconds_t>(period_us));
  }
}

/// Polls `done` every 100 ms for at most `seconds`; returns whether it became true.
template <class F>
bool waitUntil(F done, double seconds) {
  for (int i = 0; i < static_cast<int>(seconds * 10); ++i) {
    if (done()) return true;
    ::usleep(100000);
  }
  return done();
}

/// Rows of a CSV file without its header (0 when it does not exist).
inline int csvRows(const std::filesystem::path& file) {
  std::ifstream in(file);
  int n = -1;
  for (std::string line; std::getline(in, line);) ++n;
  return n < 0 ? 0 : n;
}

/// The values of column `name` of a CSV file with a header, row by row (no quoting: auvlab's own files;
/// lines may end in CRLF, as Python's csv module writes them).
inline std::vector<std::string> csvColumn(const std::filesystem::path& file, const std::string& name) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  const auto split = [](std::string l) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    std::vector<std::string> fields;
    std::stringstream ss(l);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    return fields;
  };
  const std::vector<std::string> header = split(line);
  const auto at = std::find(header.begin(), header.end(), name);
  std::vector<std::string> values;
  if (at == header.end()) return values;
  const auto column = static_cast<std::size_t>(at - header.begin());
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = split(line);
    values.push_back(column < fields.size() ? fields[column] : "");
  }
  return values;
}

inline std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace auvlab::test
