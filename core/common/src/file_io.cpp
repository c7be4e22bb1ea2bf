#include "auvlab/common/file_io.h"

#include <fcntl.h>
#include <unistd.h>
#include <algorithm>

#include <atomic>
#include <cctype>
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

namespace {
/// Writes all of `data` to `fd`, through interruptions; false (errno set) when a write fails.
bool writeAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}
}  // namespace

void writeFileAtomic(const std::string& path, const std::string& content, Durability durability) {
  static std::atomic<unsigned long> counter{0};
  std::error_code ec;
  // A link is replaced by the file (rename), unless it leads to something else than a file: replacing a
  // link such as /dev/stdout would take the device's name away from everyone.
  const fs::file_status there = fs::symlink_status(path, ec), through = fs::status(path, ec);
  if (fs::exists(there) && !fs::is_regular_file(there) &&
      !(fs::is_symlink(there) && (!fs::exists(through) || fs::is_regular_file(through))))
    throw ConfigError(SourceLocation{path, 0, 0},
                      "is not a regular file (a device, pipe, socket or folder, or a link to one); it is not "
                      "replaced");
  // O_EXCL | O_NOFOLLOW: a file or link at the temporary name is never written through. A name taken
  // (a temporary a killed process of the same pid left, as in a container where auvlab is pid 1 again)
  // moves on to the next one.
  std::string tmp;
  int fd = -1;
  for (int attempt = 0; fd < 0 && attempt < 1000; ++attempt) {
    tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) writeError(path, "cannot write file");
  // On any failure below: drop the temporary (keeping the failing call's errno), leave `path` as it was.
  auto fail = [&](const std::string& what, bool close_fd) {
    const int saved = errno;
    if (close_fd) ::close(fd);
    ::unlink(tmp.c_str());
    errno = saved;
    writeError(path, what);
  };
  if (!writeAll(fd, content.data(), content.size())) fail("write failed", true);
  const bool synced = durability == Durability::Synced;
  if (synced && ::fsync(fd) != 0) fail("write failed", true);
  if (::close(fd) != 0) fail("write failed", false);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot replace file", false);
  if (synced) syncDirectory(fs::path(path).parent_path());
}

AppendOnlyFile::AppendOnlyFile(const fs::path& path) : path_(path.string()) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd_ < 0)
    writeError(path_, errno == ELOOP ? "is a symbolic link; refusing to write through it"
                                     : "cannot open for appending");
}

AppendOnlyFile::~AppendOnlyFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendOnlyFile::append(const std::string& text) {
  const off_t before = ::lseek(fd_, 0, SEEK_END);
  if (before < 0) writeError(path_, "cannot append");
  if (writeAll(fd_, text.data(), text.size())) return;
  const int saved = errno;
  // Cut back to the last complete record; if even that fails, the reader drops a row without newline.
  const bool cut = ::ftruncate(fd_, before) == 0;
  errno = saved;
  writeError(path_, cut ? "write failed (the file is left at its last complete record)" : "write failed");
}

void makeRealDirectory(const fs::path& dir) {
  const SourceLocation where{dir.string(), 0, 0};
  std::error_code ec;
  auto is_link = [&] { return fs::is_symlink(fs::symlink_status(dir, ec)); };
  if (is_link())
    throw ConfigError(where,
                      "is a symbolic link; a run directory's folders must be real folders (refusing "
                      "to write through a link)");
  fs::create_directories(dir, ec);
  if (ec) throw ConfigError(where, "cannot create the folder: " + ec.message());
  if (is_link() || !fs::is_directory(fs::symlink_status(dir, ec)))
    throw ConfigError(where, "is not a real folder");
}

bool isWithin(const fs::path& root, const fs::path& path) {
  std::error_code root_ec, path_ec;
  const fs::path r = fs::weakly_canonical(fs::absolute(root), root_ec),
                 p = fs::weakly_canonical(fs::absolute(path), path_ec);
  if (root_ec || path_ec) return false;  // unresolvable (a loop of links): not known to be inside
  const auto in_root = std::mismatch(r.begin(), r.end(), p.begin(), p.end()).first;
  return in_root == r.end() || (std::next(in_root) == r.end() && in_root->empty());  // "root/" holds root
}

bool isLabel(const std::string& name) {
  return !name.empty() && name.size() <= 100 && name != "." && name != ".." &&
         std::all_of(name.begin(), name.end(), [](char ch) {
           return std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '_' || ch == '-';
         });
}

bool holdsOnly(const fs::path& dir, std::initializer_list<const char*> own) {
  std::error_code ec;
  if (pathKind(dir) == PathKind::Missing) return true;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (std::none_of(own.begin(), own.end(), [&](const char* o) { return name == o; })) return false;
  }
  return !ec;  // a folder that cannot be listed is not taken as empty
}

void requireWithin(const fs::path& root, const fs::path& path) {
  if (!isWithin(root, path))
    throw ConfigError(SourceLocation{path.string(), 0, 0},
                      "leads outside " + root.string() +
                          " through a symbolic link (or cannot be resolved); refusing to write there");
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
