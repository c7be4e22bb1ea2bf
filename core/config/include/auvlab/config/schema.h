#pragma once
// The scene's visitors of the describe() dialect (config/describe.h): they read a struct from YAML
// (with validation and FILE:LINE:COL errors), write it back as the resolved configuration, and list its
// keys for the reference docs (`auvlab schema`, docs/scene-reference.md).
//
//   template <class V> void describe(V& v, AuvConfig& c) {
//     v.field("mass_kg", c.mass_kg, {.min = 0.1, .max = 1e4, .unit = "kg", .doc = "dry mass"});
//     v.section("shape", c.shape);
//   }

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "auvlab/common/math.h"
#include "auvlab/config/config_node.h"
#include "auvlab/config/describe.h"
#include "auvlab/config/params.h"

namespace auvlab {

// ---------------------------------------------------------------------------------------------------
/// Reads a struct from a ConfigNode. Every error is a ConfigError at the offending entry.
class YamlReader {
 public:
  explicit YamlReader(ConfigNode node) : node_(std::move(node)) {}

  void field(const char* key, double& value, const Spec& spec = {});
  void field(const char* key, int& value, const Spec& spec = {});
  void field(const char* key, std::uint64_t& value, const Spec& spec = {});
  void field(const char* key, bool& value, const Spec& spec = {});
  void field(const char* key, std::string& value, const Spec& spec = {});
  void field(const char* key, Vec3& value, const Spec& spec = {});
  void field(const char* key, std::vector<double>& value, const Spec& spec = {});
  void field(const char* key, std::vector<Vec3>& value, const Spec& spec = {});
  /// A mapping of scalar parameters, kept with their locations for later checks.
  void field(const char* key, std::vector<ParamValue>& value, const Spec& spec = {});

  template <class T>
  void section(const char* key, T& value) {
    YamlReader sub(node_.child(key));
    describe(sub, value);
    sub.finish();
  }

  template <class T>
  void list(const char* key, std::vector<T>& items, const Spec& spec = {}) {
    auto hit = node_.get(key);
    if (!hit) {
      if (spec.required) missing(key);
      return;
    }
    if (!hit->node.IsSequence()) fail(*hit, key, "must be a list");
    if (spec.at) *spec.at = hit->location();
    items.clear();
    for (std::size_t i = 0; i < hit->node.size(); ++i) {
      const YAML::Node element = hit->node[i];
      const std::string path = node_.keyPath(key) + "[" + std::to_string(i) + "]";
      if (!element.IsMap()) fail({element, hit->file}, key, "entries must be mappings");
      YamlReader sub(ConfigNode({{element, hit->file}}, path));
      describe(sub, items.emplace_back());  // in place: no moved-from copy (and no GCC 12 false warning)
      sub.finish();
    }
  }

  /// Cross-field check: throws at `key`'s entry (or at the mapping) when `ok` is false.
  void check(bool ok, const char* key, const std::string& message);
  /// Rejects keys nobody read. Called by section()/list(), and by the owner for the root.
  void finish() { node_.rejectUnknownKeys(); }

  bool reading() const { return true; }
  bool has(const char* key) const { return node_.has(key); }
  const ConfigNode& node() const { return node_; }

 private:
  [[noreturn]] void fail(const SourcedNode& at, const char* key, const std::string& message) const;
  [[noreturn]] void missing(const char* key) const;
  double number(const SourcedNode& at, const char* key, const Spec& spec) const;

  ConfigNode node_;
};

// ---------------------------------------------------------------------------------------------------
/// Writes a struct as YAML: the resolved configuration a run directory records.
class YamlWriter {
 public:
  YamlWriter() : node_(YAML::NodeType::Map) {}

  template <class T>
  void field(const char* key, const T& value, const Spec& = {}) {
    node_[key] = encode(value);
  }
  template <class T>
  void section(const char* key, T& value) {
    YamlWriter sub;
    describe(sub, value);
    node_[key] = sub.node_;
  }
  template <class T>
  void list(const char* key, std::vector<T>& items, const Spec& = {}) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (auto& item : items) {
      YamlWriter sub;
      describe(sub, item);
      seq.push_back(sub.node_);
    }
    node_[key] = seq;
  }
  void check(bool, const char*, const std::string&) {}
  bool reading() const { return false; }
  bool has(const char*) const { return true; }

  const YAML::Node& node() const { return node_; }
  /// A value as one line of YAML (for the documentation table).
  template <class T>
  static std::string encodeForDocs(const T& v) {
    YAML::Emitter out;
    out << YAML::Flow << shortestNumbers(encode(v));
    return out.c_str();
  }
  /// `node` with every number written in its shortest form that reads back as the same double (0.04,
  /// not yaml-cpp's 0.040000000000000001): the reference shows the values as a user writes them.
  static YAML::Node shortestNumbers(const YAML::Node& node);

 private:
  static YAML::Node encode(double v) { return YAML::Node(v); }
  static YAML::Node encode(int v) { return YAML::Node(v); }
  static YAML::Node encode(std::uint64_t v) { return YAML::Node(v); }
  static YAML::Node encode(bool v) { return YAML::Node(v); }
  static YAML::Node encode(const std::string& v) { return YAML::Node(v); }
  static YAML::Node encode(const Vec3& v);
  static YAML::Node encode(const std::vector<double>& v);
  static YAML::Node encode(const std::vector<Vec3>& v);
  static YAML::Node encode(const std::vector<ParamValue>& v);

  YAML::Node node_;
};

// ---------------------------------------------------------------------------------------------------
/// Lists every field as a Markdown table row: key path, default, accepted values, unit, meaning.
/// Fields that depend on a `type` are listed for the default instance only.
class DocWriter {
 public:
  explicit DocWriter(std::string prefix = "") : prefix_(std::move(prefix)) {}

  template <class T>
  void field(const char* key, const T& value, const Spec& spec = {}) {
    row(key, YamlWriter::encodeForDocs(value), spec);
  }
  template <class T>
  void section(const char* key, T& value) {
    DocWriter sub(path(key));
    describe(sub, value);
    rows_ += sub.rows_;
  }
  template <class T>
  void list(const char* key, std::vector<T>&, const Spec& = {}) {
    DocWriter sub(path(key) + "[]");
    std::vector<T> item(1);  // on the heap: a stack T here trips GCC 12's -Wmaybe-uninitialized
    describe(sub, item.front());
    rows_ += sub.rows_;
  }
  void check(bool, const char*, const std::string&) {}
  bool reading() const { return false; }
  bool has(const char*) const { return true; }
  const std::string& rows() const { return rows_; }

 private:
  std::string path(const char* key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  void row(const char* key, const std::string& value, const Spec& spec);
  std::string prefix_;
  std::string rows_;
};

/// The Markdown reference table of T's keys.
template <class T>
std::string markdownReference() {
  DocWriter w;
  std::vector<T> value(1);  // on the heap, as in DocWriter::list
  describe(w, value.front());
  return "| key | default | accepted | unit | meaning |\n|---|---|---|---|---|\n" + w.rows();
}

/// Emits a node as block YAML with short numeric lists in flow style.
std::string emitYaml(const YAML::Node& node);

/// Reads T from a whole document (the root mapping), rejecting unknown keys.
template <class T>
T readConfig(ConfigNode root) {
  YamlReader reader(std::move(root));
  T value{};
  describe(reader, value);
  reader.finish();
  return value;
}

template <class T>
YAML::Node writeConfig(T value) {
  YamlWriter writer;
  describe(writer, value);
  return writer.node();
}

}  // namespace auvlab
