#pragma once
// One auvlab process per run directory. Two `auvlab train` (or `run`) processes writing the same
// episodes.csv and checkpoints would interleave rows and leave a checkpoint that disagrees with the
// table; the second one is refused instead (exit 2, naming the directory and the holder's pid).
//
// The lock is an flock(2) on DIR/.lock, so the kernel releases it when the holder exits in any way
// (kill -9 included): a stale lock file never blocks a resume. Advisory: only auvlab honours it.
//
// Thread safety: one instance per process and directory.

#include <filesystem>

namespace auvlab {

class RunDirectoryLock {
 public:
  /// Creates DIR if needed and takes its lock; throws ConfigError when another process holds it.
  explicit RunDirectoryLock(const std::filesystem::path& dir);
  ~RunDirectoryLock();

  /// The pid of the process holding DIR's lock, or 0 when none does (`experiment --status` asks).
  static long holder(const std::filesystem::path& dir);
  RunDirectoryLock(const RunDirectoryLock&) = delete;
  RunDirectoryLock& operator=(const RunDirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace auvlab
