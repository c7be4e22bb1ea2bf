#pragma once
// Shared by the libFuzzer harnesses (scripts/fuzz.sh, docs/testing.md). Each harness hands its input to
// one of auvlab's loaders the way a user's file would reach it. A ConfigError is the contract's answer
// to bad input; any other exception is an "internal error" for a user, i.e. a bug, and so a finding:
// the harness aborts and libFuzzer saves the input. Crashes, hangs (-timeout) and leaks are findings too.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "auvlab/common/error.h"

namespace auvlab::fuzz {

/// A folder of this process for the harness's files, made once.
inline const std::filesystem::path& workDir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("auvlab-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string writeInput(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path.string();
}

/// Runs `load`; a ConfigError is fine, anything else aborts with its message.
template <class F>
void expectOnlyConfigErrors(F&& load) {
  try {
    load();
  } catch (const ConfigError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "finding: not a ConfigError: %s\n", e.what());
    std::abort();
  }
}

}  // namespace auvlab::fuzz
