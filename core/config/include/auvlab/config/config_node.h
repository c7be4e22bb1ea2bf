#pragma once
// A view of one YAML mapping assembled from layers: the command line's --set overrides, the file itself,
// and the files it includes (highest priority first). Each value remembers the file it came from, so
// every error names FILE:LINE:COL, and relative paths resolve against the file that wrote them.
//
// Layering rule: a mapping merges key by key across layers; any other value (scalar, list) comes whole
// from the highest layer that has the key.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "auvlab/common/error.h"

namespace auvlab {

/// Bounds on every YAML document auvlab reads (files and --set values), checked before the document is
/// built, so that no input of a few kilobytes can take long or use much memory: its size, how deep
/// mappings and lists nest, and how many nodes it holds once every alias is expanded.
inline constexpr std::size_t kMaxYamlBytes = std::size_t{4} << 20;
inline constexpr std::size_t kMaxYamlDepth = 64;
inline constexpr std::uint64_t kMaxYamlNodes = 200'000;

/// One YAML node with the file it was read from.
struct SourcedNode {
  YAML::Node node;
  std::string file;

  SourceLocation location() const;
};

class ConfigNode {
 public:
  ConfigNode() = default;
  ConfigNode(std::vector<SourcedNode> layers, std::string path);

  /// Loads FILE, follows its `include:` entries (a path or a list; later entries override earlier ones;
  /// the including file overrides all), and puts each `KEY.PATH=VALUE` override on top. A FILE that is
  /// missing is "NOUN not found" (ConfigError); a folder, device or name the system refuses says so.
  static ConfigNode loadFile(const std::string& file, const std::vector<std::string>& overrides = {},
                             const std::string& noun = "file");
  /// FILE and its includes as layers (highest priority first), parsed once so that withOverrides can
  /// read them again under other overrides without parsing them again.
  static std::vector<SourcedNode> fileLayers(const std::string& file, const std::string& noun = "file");
  /// loadFile from layers fileLayers returned: the overrides on top of them. The YAML nodes are shared,
  /// not copied; reading a ConfigNode does not change them, so the layers can be read any number of times.
  static ConfigNode withOverrides(const std::vector<SourcedNode>& file_layers,
                                  const std::vector<std::string>& overrides);

  /// The value of `key` from the highest layer that has it; marks the key as used.
  std::optional<SourcedNode> get(const std::string& key);
  /// The mapping under `key`, merged over all layers (empty view where no layer has it).
  ConfigNode child(const std::string& key);
  bool has(const std::string& key) const;

  /// Dotted path of this mapping from the document root ("" for the root).
  const std::string& path() const { return path_; }
  std::string keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  /// Where this mapping starts (its highest layer), for errors about the mapping itself; for a mapping
  /// no layer has, where its parent starts.
  SourceLocation location() const;
  /// Where the highest layer read from a file starts (not an override's), else location().
  SourceLocation fileLocation() const;

  const std::vector<SourcedNode>& layers() const { return layers_; }

  /// Throws a ConfigError for the first key in any layer that no reader asked for.
  void rejectUnknownKeys(const std::set<std::string>& also_allowed = {}) const;

 private:
  /// The document's root: the override layers (parsed first, so a bad --set is reported before any file
  /// is read), then the file layers.
  static ConfigNode root(std::vector<SourcedNode> layers);

  std::vector<SourcedNode> layers_;  // highest priority first; each a YAML map
  std::string path_;
  std::set<std::string> used_;
  SourceLocation absent_at_;  // a mapping no layer has: where its parent starts (for "missing key")
};

/// Resolves `relative` against the directory of `file` (absolute paths pass through).
std::string resolveRelativeTo(const std::string& file, const std::string& relative);

}  // namespace auvlab
