#pragma once
// Checked training checkpoints. A checkpoint is a folder `ckpt-NNNNNN/` holding `learner/` (whatever
// the learner's save() wrote) and `manifest.json`: format, version, the episodes done, the agent, and
// the size and FNV-1a-64 checksum of every file. Loading verifies the manifest before any learner
// state changes, so a truncated, edited or foreign checkpoint is refused with a ConfigError (exit 2)
// that names the bad file, instead of failing half-way through a load.
//
// Version 1 manifests (before checksums) load with a warning, unchecked.
// Thread safety: free functions over the file system; one writer per checkpoint folder.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace auvlab {

inline constexpr int kCheckpointVersion = 2;

/// FNV-1a 64 of a file's bytes, as 16 hex digits (a checksum against truncation and edits, not
/// against tampering).
std::string fileChecksum(const std::filesystem::path& file);

/// Writes `manifest.json` into the checkpoint folder `dir`, listing every file already in it, with the
/// agent that trained it and the observation features (by name) it was trained on.
void sealCheckpoint(const std::filesystem::path& dir, int episodes, const std::string& agent,
                    const std::vector<std::string>& observation_features = {});

/// What a checkpoint's manifest says it holds: the agent that trained it and the observation features
/// it was trained on (empty for checkpoints written before the features were recorded). Read after
/// verifyCheckpoint.
struct CheckpointIdentity {
  std::string agent;
  std::vector<std::string> observation_features;
};
CheckpointIdentity checkpointIdentity(const std::filesystem::path& dir);

/// The checkpoint folder a user names: a run's `checkpoints/` (its `latest`), a `ckpt-NNNNNN/`, or its
/// `learner/`. ConfigError (naming `given`) when there is none.
std::filesystem::path resolveCheckpoint(const std::string& given);

/// Verifies the manifest of checkpoint folder `dir` and every file it lists; returns the episodes
/// done. ConfigError naming the first bad file otherwise.
int verifyCheckpoint(const std::filesystem::path& dir);

}  // namespace auvlab
