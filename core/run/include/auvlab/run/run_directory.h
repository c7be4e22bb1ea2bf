#pragma once
// The folder of one `auvlab run` or `auvlab train` job, the part both jobs share: held by this process
// while open (RunDirectoryLock), created when new, and, when it already holds a job of the same kind,
// continued only with --resume and the same identity (what must match for the rows to continue: scene,
// agent, seed, ...) or replaced with --overwrite where the job allows it. The identity and the resolved
// configuration are written before the first row, so a job stopped at any moment after that resumes.
//
//   DIR/config.yaml            the resolved configuration (scene, options, seed, revision)
//   DIR/.KIND-identity.yaml    what --resume compares (KIND: run or train)
//   DIR/episodes.csv           one row per episode
//   DIR/summary.json           written when the job ends
//
// Thread safety: one instance per process and directory.

#include <filesystem>
#include <string>

#include "auvlab/run/run_lock.h"

namespace auvlab {

class RunDirectory {
 public:
  struct Open {
    std::string kind;      // "run" or "train": names the identity file and the messages
    std::string identity;  // YAML text; --resume requires the directory's to be the same
    bool resume = false;
    bool overwrite = false;  // replace the rows instead (run only)
  };

  /// Takes DIR's lock and checks it against `open`: ConfigError naming episodes.csv when it holds
  /// rows and neither resume nor overwrite is given, naming config.yaml and the keys that differ when
  /// resume meets another identity. With overwrite, the previous results (rows, summary, trajectories,
  /// views) are removed, so nothing of the old run is taken for the new one's; nothing else is written.
  RunDirectory(const std::filesystem::path& dir, Open open);

  const std::filesystem::path& path() const { return dir_; }
  std::filesystem::path episodesCsv() const { return dir_ / "episodes.csv"; }
  /// True when the job continues the rows already in DIR (--resume on an existing run).
  bool resuming() const { return resuming_; }

  /// Writes config.yaml (`config_yaml`) and the identity, durably.
  void writeConfig(const std::string& config_yaml) const;
  /// Writes DIR/NAME durably (summary.json).
  void write(const std::string& name, const std::string& content) const;

 private:
  void clearResults() const;
  std::filesystem::path identityFile() const { return dir_ / ("." + open_.kind + "-identity.yaml"); }

  std::filesystem::path dir_;
  RunDirectoryLock lock_;
  Open open_;
  bool resuming_ = false;
};

}  // namespace auvlab
