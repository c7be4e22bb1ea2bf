#include "auvlab/config/config_node.h"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "auvlab/common/file_io.h"

namespace auvlab {
namespace fs = std::filesystem;

namespace {

SourceLocation markLocation(const YAML::Mark& mark, const std::string& file) {
  if (mark.is_null()) return {file, 0, 0};
  return {file, mark.line + 1, mark.column + 1};
}

/// Walks a document's parse events (no tree is built) and refuses one whose expansion would be too big:
/// an alias counts every node of what it refers to, so a "billion laughs" document of a few hundred
/// bytes is refused at its first alias past the budget, in microseconds, before yaml-cpp's tree and
/// our recursive checks would spend minutes on it.
class BoundsCheck final : public YAML::EventHandler {
 public:
  explicit BoundsCheck(std::string file) : file_(std::move(file)) {}

  // yaml-cpp 0.7 reads some malformed text (a lone ',', found by fuzz_experiment) as empty documents
  // without end; every document auvlab reads is one, so a second is refused where it starts.
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1)
      throw ConfigError(markLocation(mark, file_),
                        "the text holds more than one YAML document (a '---' line, or text yaml-cpp "
                        "cannot read, such as a stray ','); it must be one mapping");
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                const std::string&) override {
    leaf(mark, anchor);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    // An alias inside the node its anchor names (`a: &x [*x]`) makes the tree a cycle, which yaml-cpp
    // builds and every recursive reader then follows without end.
    if (std::any_of(open_.begin(), open_.end(), [&](const Open& o) { return o.anchor == anchor; }))
      throw ConfigError(markLocation(mark, file_), "an alias inside the node its anchor names (a cycle)");
    add(mark, anchor < sizes_.size() ? sizes_[anchor] : 1);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Open {
    YAML::anchor_t anchor;
    std::uint64_t start;  // expanded node count when it opened
  };
  void add(const YAML::Mark& mark, std::uint64_t nodes) {
    total_ += nodes;
    if (total_ > kMaxYamlNodes)
      throw ConfigError(markLocation(mark, file_), "the document expands to more than " +
                                                       std::to_string(kMaxYamlNodes) +
                                                       " nodes (aliases repeat what they refer to)");
  }
  void remember(YAML::anchor_t anchor, std::uint64_t size) {
    if (anchor == YAML::NullAnchor) return;
    if (sizes_.size() <= anchor) sizes_.resize(anchor + 1, 1);
    sizes_[anchor] = size;
  }
  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    add(mark, 1);
    remember(anchor, 1);
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (open_.size() >= kMaxYamlDepth)
      throw ConfigError(markLocation(mark, file_),
                        "the document nests deeper than " + std::to_string(kMaxYamlDepth) + " levels");
    add(mark, 1);
    open_.push_back({anchor, total_ - 1});
  }
  void close() {
    remember(open_.back().anchor, total_ - open_.back().start);
    open_.pop_back();
  }

  std::string file_;
  std::vector<std::uint64_t> sizes_;  // expanded size per anchor id
  std::vector<Open> open_;
  std::uint64_t total_ = 0;
  int documents_ = 0;
};

ConfigError tooLarge(const std::string& file) {
  return ConfigError(SourceLocation{file, 0, 0},
                     "the file is larger than " + std::to_string(kMaxYamlBytes / (1 << 20)) + " MiB");
}

/// yaml-cpp keeps the first of two equal keys silently; a scene with a repeated key is an error. So is
/// a key that is not a scalar (`{a: 1}: 2`, or a tagged mapping as a key, found by fuzz_experiment):
/// every reader takes keys as names.
void rejectDuplicateKeys(const YAML::Node& node, const std::string& file) {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar())
        throw ConfigError(markLocation(it->first.Mark(), file),
                          "a key must be a plain name, not a mapping or list");
      const std::string key = it->first.Scalar();
      if (!seen.insert(key).second)
        throw ConfigError(markLocation(it->first.Mark(), file),
                          "key '" + key + "' appears twice in this mapping");
      rejectDuplicateKeys(it->second, file);
    }
  } else if (node.IsSequence()) {
    for (const auto& child : node) rejectDuplicateKeys(child, file);
  }
}

/// YAML allows only printable characters (YAML 1.2, c-printable): tab, line breaks and everything from
/// the space on, except DEL. yaml-cpp 0.7 given some control characters emits null nodes without end
/// (found by fuzz_experiment: 19 bytes ran until the node bound stopped them), so they are refused first.
void rejectControlCharacters(const std::string& text, const std::string& file) {
  int line = 1, column = 1;
  for (const char ch : text) {
    const auto byte = static_cast<unsigned char>(ch);
    if ((byte < 0x20 && byte != '\t' && byte != '\n' && byte != '\r') || byte == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", byte);
      throw ConfigError(SourceLocation{file, line, column},
                        std::string("control character ") + hex + " (YAML allows only printable characters)");
    }
    if (ch == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
}

/// Parses YAML text after checking its size, characters, nesting and alias expansion (kMaxYaml*), then
/// its keys.
YAML::Node loadBounded(const std::string& text, const std::string& file) {
  if (text.size() > kMaxYamlBytes) throw tooLarge(file);
  rejectControlCharacters(text, file);
  try {
    std::istringstream events(text);
    YAML::Parser parser(events);
    BoundsCheck bounds(file);
    while (parser.HandleNextDocument(bounds)) {
    }
    YAML::Node root = YAML::Load(text);
    rejectDuplicateKeys(root, file);
    return root;
  } catch (const YAML::ParserException& e) {
    throw ConfigError(markLocation(e.mark, file), "YAML syntax error: " + e.msg);
  }
}

/// Why `file` cannot be read as a configuration file ("" when it can): one question to the system.
std::string fileProblem(const std::string& file, const std::string& noun) {
  std::string problem;
  switch (pathKind(file, &problem)) {
    case PathKind::File:
      return "";
    case PathKind::Missing:
      return noun + " not found";
    case PathKind::Directory:
      return "is a directory, not a file";
    // A device or a pipe would be read without a size bound (/dev/zero never ends) and has no folder to
    // resolve includes and meshes against.
    case PathKind::Other:
      return "is not a regular file (a device, pipe or socket)";
    case PathKind::Unusable:
      return "cannot use this path: " + problem;
  }
  return "";
}

/// A configuration file to read: the top-level file of a job, or one that an include entry names.
struct FileRequest {
  std::string file;
  std::string noun;                           // what the file is, for "NOUN not found"
  std::optional<SourceLocation> included_at;  // the include entry naming it (errors point there)
};

YAML::Node parseFile(const FileRequest& request) {
  const std::string& file = request.file;
  if (const std::string problem = fileProblem(file, request.noun); !problem.empty()) {
    if (request.included_at)
      throw ConfigError(*request.included_at, "included file '" + file + "': " + problem);
    throw ConfigError(SourceLocation{file, 0, 0}, problem);
  }
  std::error_code ec;
  const auto bytes = fs::file_size(file, ec);
  if (!ec && bytes > kMaxYamlBytes) throw tooLarge(file);
  std::ifstream in(file);
  if (!in) throw ConfigError(SourceLocation{file, 0, 0}, "cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  YAML::Node root = loadBounded(text.str(), file);
  if (root.IsNull())
    throw ConfigError(SourceLocation{file, 0, 0}, "the file is empty (it must be a YAML mapping of keys)");
  if (!root.IsMap()) throw ConfigError(markLocation(root.Mark(), file), "the document must be a mapping");
  return root;
}

/// Builds {a: {b: {c: VALUE}}} from "a.b.c=VALUE".
SourcedNode overrideLayer(const std::string& assignment) {
  const std::string name = "--set " + assignment;
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(SourceLocation{name, 0, 0}, "an override must be KEY.PATH=VALUE");
  const std::string key_path = assignment.substr(0, eq);
  if (key_path == "include" || key_path.rfind("include.", 0) == 0)
    throw ConfigError(SourceLocation{name, 0, 0},
                      "'include' cannot be overridden: includes are read from files only (name the file to "
                      "include in a scene file, or pass that file instead)");
  YAML::Node value;
  try {
    value = loadBounded(assignment.substr(eq + 1), name);
  } catch (const ConfigError& e) {
    throw ConfigError(SourceLocation{name, 0, 0}, "the value is not valid YAML: " + e.message());
  }
  std::vector<std::string> keys;
  std::stringstream ss(key_path);
  for (std::string k; std::getline(ss, k, '.');) {
    if (k.empty()) throw ConfigError(SourceLocation{name, 0, 0}, "empty key in '" + key_path + "'");
    keys.push_back(k);
  }
  YAML::Node node = value;
  for (auto it = keys.rbegin(); it != keys.rend(); ++it) {
    YAML::Node parent(YAML::NodeType::Map);
    parent[*it] = node;
    node = parent;
  }
  return {node, name};
}

/// How deep includes nest and how many files one configuration reads: limits, so that a chain of
/// thousands of files is a clear error rather than a stack overflow (found by a hostile-input corpus).
constexpr std::size_t kMaxIncludeDepth = 64;
constexpr std::size_t kMaxIncludedFiles = 1000;

/// Appends `request`'s file and, recursively, its includes to `layers` (highest priority first);
/// `stack` holds the files being read, to refuse include cycles.
void appendFileLayers(const FileRequest& request, std::vector<std::string>& stack,
                      std::vector<SourcedNode>& layers) {
  const std::string& file = request.file;
  if (stack.size() >= kMaxIncludeDepth || layers.size() >= kMaxIncludedFiles)
    throw ConfigError(request.included_at.value_or(SourceLocation{file, 0, 0}),
                      "includes nest more than " + std::to_string(kMaxIncludeDepth) +
                          " deep or name more than " + std::to_string(kMaxIncludedFiles) +
                          " files (the limit of one configuration)");
  std::error_code ec;
  std::string canonical = fs::weakly_canonical(file, ec).string();
  if (ec) canonical = fs::absolute(file).lexically_normal().string();  // (/dev/stdin: parseFile says why)
  if (std::find(stack.begin(), stack.end(), canonical) != stack.end())
    throw ConfigError(request.included_at.value_or(SourceLocation{file, 0, 0}),
                      "include cycle through '" + file + "'");
  stack.push_back(canonical);
  YAML::Node root = parseFile(request);
  layers.push_back({root, file});
  if (YAML::Node inc = root["include"]) {
    std::vector<YAML::Node> entries;
    if (inc.IsScalar()) {
      entries.push_back(inc);
    } else if (inc.IsSequence()) {
      for (const auto& e : inc) entries.push_back(e);
    } else {
      throw ConfigError(markLocation(inc.Mark(), file), "'include' must be a file name or a list of them");
    }
    // Later includes override earlier ones, so they come first (higher priority) in the layer list.
    for (auto it = entries.rbegin(); it != entries.rend(); ++it) {
      if (!it->IsScalar())
        throw ConfigError(markLocation(it->Mark(), file), "'include' entries must be file names");
      appendFileLayers(
          {resolveRelativeTo(file, it->as<std::string>()), "file", markLocation(it->Mark(), file)}, stack,
          layers);
    }
  }
  stack.pop_back();
}

}  // namespace

SourceLocation SourcedNode::location() const {
  return markLocation(node.Mark(), file);
}

std::string resolveRelativeTo(const std::string& file, const std::string& relative) {
  // Absolute, so a resolved configuration names the same files from any working directory.
  fs::path p(relative);
  if (p.is_absolute()) return p.lexically_normal().string();
  fs::path base = fs::path(file).parent_path();
  if (base.empty()) base = ".";
  return fs::absolute(base / p).lexically_normal().string();
}

ConfigNode::ConfigNode(std::vector<SourcedNode> layers, std::string path)
    : layers_(std::move(layers)), path_(std::move(path)) {}

namespace {
std::vector<SourcedNode> overrideLayers(const std::vector<std::string>& overrides) {
  std::vector<SourcedNode> layers;
  for (auto it = overrides.rbegin(); it != overrides.rend(); ++it) layers.push_back(overrideLayer(*it));
  return layers;
}
}  // namespace

ConfigNode ConfigNode::root(std::vector<SourcedNode> layers) {
  ConfigNode node(std::move(layers), "");
  node.used_.insert("include");
  return node;
}

ConfigNode ConfigNode::loadFile(const std::string& file, const std::vector<std::string>& overrides,
                                const std::string& noun) {
  std::vector<SourcedNode> layers = overrideLayers(overrides);  // first: a bad --set before any file
  const std::vector<SourcedNode> files = fileLayers(file, noun);
  layers.insert(layers.end(), files.begin(), files.end());
  return root(std::move(layers));
}

std::vector<SourcedNode> ConfigNode::fileLayers(const std::string& file, const std::string& noun) {
  std::vector<SourcedNode> layers;
  std::vector<std::string> stack;
  appendFileLayers({file, noun, std::nullopt}, stack, layers);
  return layers;
}

ConfigNode ConfigNode::withOverrides(const std::vector<SourcedNode>& file_layers,
                                     const std::vector<std::string>& overrides) {
  std::vector<SourcedNode> layers = overrideLayers(overrides);
  layers.insert(layers.end(), file_layers.begin(), file_layers.end());
  return root(std::move(layers));
}

bool ConfigNode::has(const std::string& key) const {
  return std::any_of(layers_.begin(), layers_.end(), [&](const SourcedNode& l) { return bool(l.node[key]); });
}

std::optional<SourcedNode> ConfigNode::get(const std::string& key) {
  for (const auto& layer : layers_) {
    if (YAML::Node v = layer.node[key]) {
      used_.insert(key);
      return SourcedNode{v, layer.file};
    }
  }
  return std::nullopt;
}

ConfigNode ConfigNode::child(const std::string& key) {
  std::vector<SourcedNode> sub;
  for (const auto& layer : layers_) {
    YAML::Node v = layer.node[key];
    if (!v) continue;
    used_.insert(key);
    if (v.IsNull()) continue;  // "key:" with nothing under it: an empty mapping
    if (!v.IsMap())
      throw ConfigError(markLocation(v.Mark(), layer.file), "'" + keyPath(key) + "' must be a mapping");
    sub.push_back({v, layer.file});
    // A mapping merges across layers; stop at nothing.
  }
  ConfigNode out(std::move(sub), keyPath(key));
  if (out.layers_.empty()) out.absent_at_ = fileLocation();  // a missing section's keys: its parent's file
  return out;
}

SourceLocation ConfigNode::location() const {
  if (layers_.empty()) return absent_at_;
  return layers_.front().location();
}

SourceLocation ConfigNode::fileLocation() const {
  for (const auto& layer : layers_)
    if (layer.file.rfind("--set ", 0) != 0) return layer.location();  // not an override's layer
  return location();
}

void ConfigNode::rejectUnknownKeys(const std::set<std::string>& also_allowed) const {
  for (const auto& layer : layers_) {
    for (auto it = layer.node.begin(); it != layer.node.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      if (used_.count(key) || also_allowed.count(key)) continue;
      throw ConfigError(markLocation(it->first.Mark(), layer.file), "unknown key '" + keyPath(key) + "'");
    }
  }
}

}  // namespace auvlab
