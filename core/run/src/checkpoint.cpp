#include "auvlab/run/checkpoint.h"

#include <spdlog/spdlog.h>

#include <array>
#include <fstream>
#include <nlohmann/json.hpp>

#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"
#include "auvlab/run/episode_runner.h"

namespace auvlab {
namespace fs = std::filesystem;

namespace {
ConfigError badCheckpoint(const fs::path& file, const std::string& what) {
  return ConfigError(SourceLocation{file.string(), 0, 0}, "not a usable checkpoint: " + what);
}
}  // namespace

std::string fileChecksum(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw badCheckpoint(file, "cannot be read");
  std::uint64_t h = 0xcbf29ce484222325ull;
  std::array<char, 1 << 16> buf{};
  while (in) {
    in.read(buf.data(), buf.size());
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[static_cast<std::size_t>(i)]);
      h *= 0x100000001b3ull;
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

void sealCheckpoint(const fs::path& dir, int episodes, const std::string& agent,
                    const std::vector<std::string>& observation_features) {
  nlohmann::json files = nlohmann::json::object();
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file() || entry.path().filename() == "manifest.json") continue;
    files[fs::relative(entry.path(), dir).generic_string()] = {{"bytes", entry.file_size()},
                                                               {"fnv1a64", fileChecksum(entry.path())}};
  }
  const nlohmann::json manifest = {{"format", "auvlab-checkpoint"},
                                   {"version", kCheckpointVersion},
                                   {"episodes", episodes},
                                   {"agent", agent},
                                   {"observation_features", observation_features},
                                   {"files", files}};
  writeFileAtomic((dir / "manifest.json").string(), manifest.dump(2) + "\n");
}

fs::path resolveCheckpoint(const std::string& given) {
  fs::path path(given);
  if (pathKind(path / "latest") == PathKind::File)  // a run's checkpoints folder
    path = path / readTextFile((path / "latest").string());
  if (path.filename() == "learner") path = path.parent_path();
  if (pathKind(path) != PathKind::Directory || pathKind(path / "manifest.json") != PathKind::File)
    throw ConfigError(SourceLocation{given, 0, 0},
                      "checkpoint not found (expected a checkpoints folder, ckpt-NNNNNN or its learner/, "
                      "with manifest.json)");
  return path;
}

namespace {
int verifyManifest(const fs::path& dir, const fs::path& manifest_file, const nlohmann::json& m);
}  // namespace

CheckpointIdentity checkpointIdentity(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  const nlohmann::json m = nlohmann::json::parse(readTextFile(file.string()), nullptr, false);
  CheckpointIdentity id;
  if (!m.is_object()) throw badCheckpoint(file, "manifest is not JSON");
  if (m.contains("agent") && m.at("agent").is_string()) id.agent = m.at("agent").get<std::string>();
  if (m.contains("observation_features") && m.at("observation_features").is_array())
    for (const auto& f : m.at("observation_features"))
      if (f.is_string()) id.observation_features.push_back(f.get<std::string>());
  return id;
}

int verifyCheckpoint(const fs::path& dir) {
  const fs::path manifest_file = dir / "manifest.json";
  nlohmann::json m;
  try {
    m = nlohmann::json::parse(readTextFile(manifest_file.string()));
  } catch (const nlohmann::json::exception& e) {
    throw badCheckpoint(manifest_file, std::string("manifest is not JSON (") + e.what() + ")");
  }
  try {
    return verifyManifest(dir, manifest_file, m);
  } catch (const nlohmann::json::exception& e) {
    // A key of the wrong type ("version": "2", a file entry that is not an object).
    throw badCheckpoint(manifest_file, std::string("malformed manifest (") + e.what() + ")");
  }
}

namespace {
int verifyManifest(const fs::path& dir, const fs::path& manifest_file, const nlohmann::json& m) {
  if (!m.is_object() || m.value("format", "") != "auvlab-checkpoint" || !m.contains("episodes") ||
      !m.at("episodes").is_number_integer())
    throw badCheckpoint(manifest_file, "no auvlab-checkpoint manifest with the episodes done");
  const int version =
      m.contains("version") && m.at("version").is_number_integer() ? m.at("version").get<int>() : 0;
  if (version == 1) {
    spdlog::warn("{}: a version 1 checkpoint, without checksums: loaded unchecked", dir.string());
  } else if (version != kCheckpointVersion) {
    throw badCheckpoint(manifest_file, "format version " + std::to_string(version) +
                                           ", this auvlab reads 1 and " + std::to_string(kCheckpointVersion));
  } else {
    if (!m.contains("files") || !m.at("files").is_object() || m.at("files").empty())
      throw badCheckpoint(manifest_file, "the manifest lists no files");
    for (const auto& [name, info] : m.at("files").items()) {
      const fs::path relative = fs::path(name).lexically_normal();
      if (relative.empty() || relative.is_absolute() || *relative.begin() == "..")
        throw badCheckpoint(manifest_file, "lists '" + name + "', which is not a file inside the checkpoint");
      const fs::path file = dir / relative;
      if (pathKind(file) != PathKind::File) throw badCheckpoint(file, "missing (listed in manifest.json)");
      if (fs::file_size(file) != info.value("bytes", std::uintmax_t{0}))
        throw badCheckpoint(file,
                            "size " + std::to_string(fs::file_size(file)) + " bytes, the manifest says " +
                                std::to_string(info.value("bytes", std::uintmax_t{0})) + " (truncated?)");
      if (fileChecksum(file) != info.value("fnv1a64", std::string()))
        throw badCheckpoint(file, "checksum differs from manifest.json (the file was changed)");
    }
  }
  return m.at("episodes").get<int>();
}
}  // namespace

}  // namespace auvlab
