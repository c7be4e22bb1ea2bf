#pragma once
// Where two resolved scenes (the `scene:` of run directories' config.yaml) differ: for a regression
// check (a scene file edited since the record) and a grid (a scene file edited under its finished cells).
//
// Thread safety: free functions over their arguments.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace auvlab {

/// Whether keys written on one side only count as differences: a record made by this build (MustMatch),
/// or cells run by a build of another version, whose resolved scene may hold more or fewer keys, each at
/// its default (CommonOnly).
enum class SceneKeys { MustMatch, CommonOnly };

inline std::string yamlText(const YAML::Node& n) {
  YAML::Emitter out;
  out << YAML::Flow << n;
  return out.c_str();
}

/// The first key path where two resolved scenes differ, as "KEY WAS -> NOW" ("" when none). A file entry
/// (a resolved scene names its files by absolute path) compares by file name, so that a record made in
/// another checkout matches.
inline std::string sceneDifference(const YAML::Node& was, const YAML::Node& now, const std::string& at,
                                   SceneKeys keys) {
  namespace fs = std::filesystem;
  const auto change = [&] { return at + " " + yamlText(was) + " -> " + yamlText(now); };
  if (was.Type() != now.Type()) return change();
  if (was.IsScalar()) {
    const std::string &a = was.Scalar(), &b = now.Scalar();
    const bool files = a.rfind('/', 0) == 0 && b.rfind('/', 0) == 0;
    return (files ? fs::path(a).filename() == fs::path(b).filename() : a == b) ? "" : change();
  }
  if (was.IsSequence()) {
    if (was.size() != now.size()) return change();
    for (std::size_t i = 0; i < was.size(); ++i)
      if (auto d = sceneDifference(was[i], now[i], at + "[" + std::to_string(i) + "]", keys); !d.empty())
        return d;
    return "";
  }
  if (!was.IsMap()) return "";
  const bool must_match = keys == SceneKeys::MustMatch;
  for (const auto& kv : was) {
    const std::string key = kv.first.Scalar();
    if (!now[key]) {
      if (must_match) return at + "." + key + " removed";
      continue;
    }
    if (auto d = sceneDifference(kv.second, now[key], at + "." + key, keys); !d.empty()) return d;
  }
  if (must_match)
    for (const auto& kv : now)
      if (!was[kv.first.Scalar()]) return at + "." + kv.first.Scalar() + " added";
  return "";
}

/// The resolved scene as one text with every file entry by its file name (as sceneDifference compares
/// them), so that a checkout moved elsewhere gives the same text.
inline void appendSceneText(const YAML::Node& n, std::string& out) {
  if (n.IsScalar()) {
    const std::string& v = n.Scalar();
    out += v.rfind('/', 0) == 0 ? std::filesystem::path(v).filename().string() : v;
  } else if (n.IsSequence()) {
    out += "[";
    for (const auto& item : n) appendSceneText(item, out), out += ",";
    out += "]";
  } else if (n.IsMap()) {
    out += "{";
    for (const auto& kv : n) out += kv.first.Scalar() + ":", appendSceneText(kv.second, out), out += ",";
    out += "}";
  }
}

/// A digest of a resolved scene (FNV-1a 64 of appendSceneText, 16 hex digits): `auvlab tune --resume`
/// refuses a study's scene that no longer resolves as it did.
inline std::string sceneDigest(const YAML::Node& scene) {
  std::string text;
  appendSceneText(scene, text);
  std::uint64_t h = 14695981039346656037ULL;
  for (const unsigned char ch : text) h = (h ^ ch) * 1099511628211ULL;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace auvlab
