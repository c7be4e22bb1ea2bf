#pragma once
// Small file helpers every layer uses: read a text file, write one durably, the binary's revision.
//
// A durable write survives `kill -9` and power loss at any moment: the content goes to a temporary file
// with a name no other writer uses (path, pid, a per-process counter), is fsync'ed, renamed over the
// target (atomic on POSIX) and the directory is fsync'ed, so the target always holds the old or the new
// content, never neither nor a mix.
//
// Thread safety: the functions are safe to call from several threads on different paths.

#include <filesystem>
#include <initializer_list>
#include <string>

namespace auvlab {

/// What a path names, asked without std::filesystem's exceptions: Unusable when the system refuses the
/// name itself (a component over 255 bytes, a loop of links, no permission to look), with the reason in
/// `problem` when given. Input paths are asked this way, so that such a name is a clear error (exit 2),
/// not an exception that escapes as an internal error (found by fuzz_experiment).
enum class PathKind { Missing, File, Directory, Other, Unusable };
PathKind pathKind(const std::filesystem::path& path, std::string* problem = nullptr);

/// The whole content of a text file ("" when it cannot be read).
std::string readTextFile(const std::string& path);

/// How a whole-file write reaches the disk. Both are atomic (the file holds the old or the new content,
/// whatever stops the process); Synced also survives power loss (fsync of the file and its folder).
enum class Durability { Synced, AtomicOnly };

/// Writes `content` to `path` atomically (see above). The temporary file is created exclusively and
/// never through a link, and the rename replaces a link planted at `path` instead of writing through it.
/// ConfigError naming `path` when the file cannot be written (a missing folder, a full disk) or when what
/// is at `path` is not a regular file or a link (a device, pipe, socket or folder is not replaced); the
/// old content is then left as it was.
void writeFileAtomic(const std::string& path, const std::string& content,
                     Durability durability = Durability::Synced);

/// A file that grows by whole records (a table's rows): opened for appending without following a link
/// at its name, each append written whole or not at all. A failed append (a full disk) cuts the file
/// back to its size before it and throws ConfigError naming the file, so the file always ends after a
/// complete record.
/// Thread safety: one instance per file; not safe to share between threads.
class AppendOnlyFile {
 public:
  explicit AppendOnlyFile(const std::filesystem::path& path);
  ~AppendOnlyFile();
  AppendOnlyFile(const AppendOnlyFile&) = delete;
  AppendOnlyFile& operator=(const AppendOnlyFile&) = delete;

  void append(const std::string& text);

 private:
  std::string path_;
  int fd_ = -1;
};

/// Creates the folder `dir` (and its parents) for a job to write into and checks that `dir` itself is a
/// real folder, not a link to one elsewhere: ConfigError naming it otherwise. The folders a run
/// directory holds (trajectories/, checkpoints/, ...) are made this way, so that a link planted in a
/// shared run directory cannot send a job's files outside it.
void makeRealDirectory(const std::filesystem::path& dir);

/// Throws ConfigError naming `path` when it lies outside the folder `root` once the links of what exists
/// of it are followed: a link planted in a shared run directory (at `cells/`, say) must not send a job's
/// files elsewhere. Links that stay inside `root` (the runner's own, for shared trainings) are fine.
void requireWithin(const std::filesystem::path& root, const std::filesystem::path& path);
/// Whether `path` is `root` or lies inside it, links followed as requireWithin follows them.
bool isWithin(const std::filesystem::path& root, const std::filesystem::path& path);

/// Whether `name` can name one folder a job writes (a cell's scene or agent, a regression case): 1 to 100
/// letters, digits, '.', '_' and '-', not "." or "..". kLabelRule says so in an error message.
bool isLabel(const std::string& name);
inline constexpr const char* kLabelRule = "1 to 100 letters, digits, '.', '_' and '-'";

/// Whether every entry of the folder `dir` is named in `own` (a missing folder holds none): an output
/// folder is taken only when it is new, empty, or holds what a job of the same kind leaves.
bool holdsOnly(const std::filesystem::path& dir, std::initializer_list<const char*> own);

/// fsync of every regular file under `dir` and of every folder in it, `dir` included: what a folder
/// that is about to be renamed into place needs.
void syncTree(const std::filesystem::path& dir);

/// fsync of one folder (after a rename into it).
void syncDirectory(const std::filesystem::path& dir);

/// The git revision this binary was built from ("-dirty" with uncommitted changes, "unknown" outside a
/// checkout), fixed at build time: a run records the code that ran, not the tree that is current.
std::string gitRevision();

}  // namespace auvlab
