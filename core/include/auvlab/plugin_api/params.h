#pragma once
// Declared parameters: every plugin (learner, planner, backend) and built-in agent lists its
// parameters by name with a type, a default and a range (in the manner of OMPL's ParamSet). Values come
// from a scene or experiment file (`agent: {name: ..., params: {...}}`) or `--set agent.params.X=...`;
// an unknown name or a value out of range is a ConfigError at the value's FILE:LINE:COL.

#include <limits>
#include <map>
#include <string>
#include <vector>

#include "auvlab/common/error.h"

namespace auvlab {

struct ParamDecl {
  enum class Type { Real, Int, Bool, String };
  std::string name;
  Type type = Type::Real;
  std::string default_value;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  // for strings
  std::string doc;

  static ParamDecl real(std::string name, double def, double lo, double hi, std::string doc);
  static ParamDecl integer(std::string name, long def, long lo, long hi, std::string doc);
  static ParamDecl flag(std::string name, bool def, std::string doc);
  static ParamDecl text(std::string name, std::string def, std::vector<std::string> choices, std::string doc);
  const char* typeName() const;
};

/// A value as written in a file, with where it was written.
struct ParamValue {
  std::string key;
  std::string value;
  SourceLocation where;
};

/// Resolved parameter values: every declared name has a value (given or default).
class ParamSet {
 public:
  ParamSet() = default;
  /// Checks `given` against `decls` (unknown names, types, ranges) and fills in defaults.
  ParamSet(const std::vector<ParamDecl>& decls, const std::vector<ParamValue>& given,
           const std::string& owner);

  double real(const std::string& name) const;
  long integer(const std::string& name) const;
  bool flag(const std::string& name) const;
  const std::string& text(const std::string& name) const;
  const std::map<std::string, std::string>& values() const { return values_; }

 private:
  const std::string& raw(const std::string& name) const;
  std::map<std::string, std::string> values_;
};

}  // namespace auvlab
