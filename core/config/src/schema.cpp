#include "auvlab/config/schema.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "auvlab/common/file_io.h"

namespace auvlab {

namespace {
std::string describeRange(const Spec& spec) {
  std::ostringstream os;
  os << (spec.exclusive_min ? "(" : "[") << spec.min << ", " << spec.max << "]";
  return os.str();
}
}  // namespace

void YamlReader::fail(const SourcedNode& at, const char* key, const std::string& message) const {
  throw ConfigError(at.location(), "'" + node_.keyPath(key) + "' " + message);
}

void YamlReader::missing(const char* key) const {
  throw ConfigError(node_.location(), "missing required key '" + node_.keyPath(key) + "'");
}

void YamlReader::check(bool ok, const char* key, const std::string& message) {
  if (ok) return;
  auto hit = node_.get(key);
  if (hit) fail(*hit, key, message);
  throw ConfigError(node_.location(), "'" + node_.keyPath(key) + "' " + message);
}

double YamlReader::number(const SourcedNode& at, const char* key, const Spec& spec) const {
  if (!at.node.IsScalar()) fail(at, key, "must be a number");
  double v = 0.0;
  try {
    v = at.node.as<double>();
  } catch (const YAML::Exception&) {
    fail(at, key, "must be a number, got '" + at.node.Scalar() + "'");
  }
  if (!std::isfinite(v)) fail(at, key, "must be finite");
  const bool below = spec.exclusive_min ? v <= spec.min : v < spec.min;
  if (below || v > spec.max) {
    std::ostringstream os;
    os << "= " << v << " is out of range " << describeRange(spec);
    if (*spec.unit) os << " " << spec.unit;
    fail(at, key, os.str());
  }
  return v;
}

void YamlReader::field(const char* key, double& value, const Spec& spec) {
  auto hit = node_.get(key);
  if (!hit) {
    if (spec.required) missing(key);
    return;
  }
  value = number(*hit, key, spec);
}

void YamlReader::field(const char* key, int& value, const Spec& spec) {
  auto hit = node_.get(key);
  if (!hit) {
    if (spec.required) missing(key);
    return;
  }
  const double v = number(*hit, key, spec);
  if (v != std::floor(v) || std::abs(v) > 2e9) fail(*hit, key, "must be an integer");
  value = static_cast<int>(v);
}

void YamlReader::field(const char* key, std::uint64_t& value, const Spec& spec) {
  auto hit = node_.get(key);
  if (!hit) {
    if (spec.required) missing(key);
    return;
  }
  try {
    value = hit->node.as<std::uint64_t>();
  } catch (const YAML::Exception&) {
    fail(*hit, key, "must be a non-negative integer, got '" + hit->node.Scalar() + "'");
  }
  number(*hit, key, spec);  // range check
}

void YamlReader::field(const char* key, bool& value, const Spec& spec) {
  auto hit = node_.get(key);
  if (!hit) {
    if (spec.required) missing(key);
    return;
  }
  try {
    value = hit->node.as<bool>();
  } catch (const YAML::Exception&) {
    fail(*hit, key, "must be true or false, got '" + hit->node.Scalar() + "'");
  }
}

void YamlReader::field(const char* key, std::string& value, const Spec& spec) {
  auto hit = node_.get(key);
  if (!hit) {
    if (spec.required) missing(key);
    return;
  }
  if (!hit->node.IsScalar()) fail(*hit, key, "must be a string");
  value = hit->node.Scalar();
  if (spec.at) *spec.at = hit->location();
  if (!spec.choices.empty() &&
      std::find(spec.choices.begin(), spec.choices.end(), value) == spec.choices.end()) {
    std::string list;
    for (const auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
    fail(*hit, key, "= '" + value + "' is not one of: " + list);
  }
  if (spec.path && value.empty()) {
    if (spec.required) fail(*hit, key, "must name a file");  // else "" is none, as the writer writes it
  } else if (spec.path) {
    value = resolveRelativeTo(hit->file, value);
    std::string problem;
    const PathKind kind = pathKind(value, &problem);
    if (kind == PathKind::Missing) fail(*hit, key, "names a file that does not exist: " + value);
    if (kind == PathKind::Unusable)
      fail(*hit, key, "names a path the system refuses (" + problem + "): " + value);
  }
}

void YamlReader::field(const char* key, Vec3& value, const Spec& spec) {
  auto hit = node_.get(key);
  if (!hit) {
    if (spec.required) missing(key);
    return;
  }
  if (!hit->node.IsSequence() || hit->node.size() != 3) fail(*hit, key, "must be a list of 3 numbers");
  for (int i = 0; i < 3; ++i) value[i] = number({hit->node[i], hit->file}, key, spec);
}

void YamlReader::field(const char* key, std::vector<double>& value, const Spec& spec) {
  auto hit = node_.get(key);
  if (!hit) {
    if (spec.required) missing(key);
    return;
  }
  if (!hit->node.IsSequence()) fail(*hit, key, "must be a list of numbers");
  value.clear();
  for (std::size_t i = 0; i < hit->node.size(); ++i)
    value.push_back(number({hit->node[i], hit->file}, key, spec));
}

void YamlReader::field(const char* key, std::vector<Vec3>& value, const Spec& spec) {
  auto hit = node_.get(key);
  if (!hit) {
    if (spec.required) missing(key);
    return;
  }
  if (!hit->node.IsSequence()) fail(*hit, key, "must be a list of [x, y, z] points");
  value.clear();
  for (std::size_t i = 0; i < hit->node.size(); ++i) {
    const YAML::Node p = hit->node[i];
    if (!p.IsSequence() || p.size() != 3) fail({p, hit->file}, key, "entries must be lists of 3 numbers");
    Vec3 v;
    for (int k = 0; k < 3; ++k) v[k] = number({p[k], hit->file}, key, spec);
    value.push_back(v);
  }
}

void YamlReader::field(const char* key, std::vector<ParamValue>& value, const Spec& spec) {
  // Merged over layers like a section, so --set agent.params.X=... adds to a file's params.
  if (!node_.has(key)) {
    if (spec.required) missing(key);
    return;
  }
  ConfigNode sub = node_.child(key);
  value.clear();
  std::set<std::string> seen;
  for (const auto& layer : sub.layers()) {
    for (auto it = layer.node.begin(); it != layer.node.end(); ++it) {
      const std::string name = it->first.Scalar();
      if (!seen.insert(name).second) continue;  // a higher layer already set it
      if (!it->second.IsScalar()) fail({it->second, layer.file}, key, "values must be scalars");
      value.push_back({name, it->second.Scalar(), SourcedNode{it->second, layer.file}.location()});
    }
  }
}

YAML::Node YamlWriter::encode(const std::vector<ParamValue>& v) {
  YAML::Node n(YAML::NodeType::Map);
  for (const auto& p : v) n[p.key] = YAML::Load(p.value);
  return n;
}

YAML::Node YamlWriter::encode(const Vec3& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) n.push_back(v[i]);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

YAML::Node YamlWriter::encode(const std::vector<double>& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (double x : v) n.push_back(x);
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

YAML::Node YamlWriter::encode(const std::vector<Vec3>& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (const auto& p : v) n.push_back(encode(p));
  return n;
}

void DocWriter::row(const char* key, const std::string& value, const Spec& spec) {
  std::string accepted;
  if (!spec.choices.empty()) {
    for (const auto& c : spec.choices) accepted += (accepted.empty() ? "" : ", ") + c;
  } else if (std::isfinite(spec.min) || std::isfinite(spec.max)) {
    std::ostringstream os;
    os << (spec.exclusive_min ? "(" : "[") << spec.min << ", " << spec.max << "]";
    accepted = os.str();
  }
  if (spec.path) accepted = "file path (relative to the file)";
  if (spec.required) accepted += accepted.empty() ? "required" : ", required";
  rows_ += "| `" + path(key) + "` | `" + (value.empty() ? "\"\"" : value) + "` | " + accepted + " | " +
           spec.unit + " | " + spec.doc + " |\n";
}

YAML::Node YamlWriter::shortestNumbers(const YAML::Node& node) {
  if (node.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (const auto& item : node) out.push_back(shortestNumbers(item));
    return out;
  }
  if (node.IsMap()) {
    YAML::Node out(YAML::NodeType::Map);
    for (const auto& kv : node) out[kv.first] = shortestNumbers(kv.second);
    return out;
  }
  if (!node.IsScalar()) return node;
  const std::string& text = node.Scalar();
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || text.find('.') == std::string::npos)
    return node;
  char buf[32];
  const auto written = std::to_chars(buf, buf + sizeof buf, v);
  return YAML::Node(std::string(buf, written.ptr));
}

std::string emitYaml(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetDoublePrecision(15);  // round-trips every value written with up to 15 digits
  out << node;
  return std::string(out.c_str()) + "\n";
}

}  // namespace auvlab
