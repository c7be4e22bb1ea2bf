#pragma once
// Helpers shared by the test suites: paths to the source tree and small scenes written on the fly.

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace auvlab::test {

inline std::string sourcePath(const std::string& relative) {
  return std::string(AUVLAB_SOURCE_DIR) + "/" + relative;
}
inline std::string binaryPath(const std::string& relative) {
  return std::string(AUVLAB_BINARY_DIR) + "/" + relative;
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

/// Runs the built `auvlab` with `args`; returns its exit code and its merged stdout and stderr.
inline std::pair<int, std::string> runAuvlab(const std::string& args) {
  FILE* p = popen((binaryPath("bin/auvlab") + " " + args + " 2>&1").c_str(), "r");
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  return {WEXITSTATUS(pclose(p)), out};
}

inline std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace auvlab::test
