#include "auvlab/common/file_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "auvlab/common/error.h"

namespace fs = std::filesystem;

namespace auvlab {
namespace {

/// fsync of an open path (file or folder); false when it cannot be opened or synced.
bool syncPath(const fs::path& p, int flags) {
  const int fd = ::open(p.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

[[noreturn]] void writeError(const std::string& path, const std::string& what) {
  throw ConfigError(SourceLocation{path, 0, 0}, what + ": " + std::strerror(errno));
}

}  // namespace

PathKind pathKind(const std::filesystem::path& path, std::string* problem) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (st.type() == std::filesystem::file_type::not_found) return PathKind::Missing;
  if (ec) {
    if (problem) *problem = ec.message();
    return PathKind::Unusable;
  }
  switch (st.type()) {
    case std::filesystem::file_type::regular:
      return PathKind::File;
    case std::filesystem::file_type::directory:
      return PathKind::Directory;
    default:
      return PathKind::Other;
  }
}

std::string readTextFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeFileAtomic(const std::string& path, const std::string& content) {
  static std::atomic<unsigned long> counter{0};
  const std::string tmp =
      path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) writeError(path, "cannot write file");
  // On any failure below: drop the temporary (keeping the failing call's errno), leave `path` as it was.
  auto fail = [&](const std::string& what, bool close_fd) {
    const int saved = errno;
    if (close_fd) ::close(fd);
    ::unlink(tmp.c_str());
    errno = saved;
    writeError(path, what);
  };
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write failed", true);
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("write failed", true);
  if (::close(fd) != 0) fail("write failed", false);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot replace file", false);
  syncDirectory(fs::path(path).parent_path());
}

void syncDirectory(const fs::path& dir) {
  syncPath(dir.empty() ? fs::path(".") : dir, O_RDONLY | O_DIRECTORY);
}

void syncTree(const fs::path& dir) {
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file())
      syncPath(entry.path(), O_RDONLY);
    else if (entry.is_directory())
      syncDirectory(entry.path());
  }
  syncDirectory(dir);
}

}  // namespace auvlab
