#include "auvlab/run/run_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "auvlab/common/error.h"

namespace auvlab {
namespace fs = std::filesystem;

RunDirectoryLock::RunDirectoryLock(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw ConfigError(SourceLocation{dir.string(), 0, 0}, "cannot create the run directory: " + ec.message());
  const std::string file = (dir / ".lock").string();
  // O_NOFOLLOW: a link planted at .lock would otherwise have the pid written over the file it names.
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw ConfigError(SourceLocation{file, 0, 0},
                      errno == ELOOP ? std::string("is a symbolic link; refusing to open the lock through it")
                                     : std::string("cannot open: ") + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char holder[32] = {};
    const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
    ::close(fd_);
    fd_ = -1;
    throw ConfigError(
        SourceLocation{dir.string(), 0, 0},
        "the run directory is in use by another auvlab process" +
            (n > 0 ? " (pid " + std::string(holder, static_cast<std::size_t>(n)) + ")" : std::string()) +
            "; wait for it to finish or stop it");
  }
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) < 0) {
    // The lock holds without the pid; the pid only improves the message of a refused second process.
  }
}

long RunDirectoryLock::holder(const fs::path& dir) {
  // Read from /proc/locks rather than probed with flock: a probe would hold the lock for a moment and
  // could refuse a process starting on the directory just then.
  struct stat st = {};
  if (::stat((dir / ".lock").c_str(), &st) != 0) return 0;
  char id[64];
  std::snprintf(id, sizeof id, "%02x:%02x:%llu", major(st.st_dev), minor(st.st_dev),
                static_cast<unsigned long long>(st.st_ino));
  std::ifstream locks("/proc/locks");
  for (std::string line; std::getline(locks, line);) {
    std::istringstream fields(line);
    std::string n, kind, mode, access, pid, where;
    fields >> n >> kind;
    if (kind == "->") fields >> kind;  // a waiter
    fields >> mode >> access >> pid >> where;
    if (kind == "FLOCK" && where == id) return std::strtol(pid.c_str(), nullptr, 10);
  }
  return 0;
}

RunDirectoryLock::~RunDirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the descriptor releases the flock
}

}  // namespace auvlab
