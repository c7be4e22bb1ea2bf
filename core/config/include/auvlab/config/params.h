#pragma once
// Declared parameters: every plugin (learner, planner, backend) and built-in agent lists its
// parameters by name with a type, a default and a range (in the manner of OMPL's ParamSet). Values come
// from a scene or experiment file (`agent: {name: ..., params: {...}}`) or `--set agent.params.X=...`;
// an unknown name or a value out of range is a ConfigError at the value's FILE:LINE:COL.
//
// A declaration may also say where `auvlab tune` searches the parameter (ParamSearch, docs/tuning.md):
// the search space is the plugin's own, declared with the parameter, and `auvlab plugins --json` shows
// it ("search"). A plugin whose declarations come from a describe() list (plugin_api/typed_params.h)
// adds its search spaces to that list's declarations with withSearch().
//
// Part of the configuration layer (the scene's types and the schema read parameter values too);
// plugins include it as plugin_api/params.h.
//
// Thread safety: plain values; a const ParamSet may be read from any thread.

#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "auvlab/common/error.h"

namespace auvlab {

/// Where `auvlab tune` searches a parameter: a numeric range (log-uniform when `log`), or a set of
/// values. A default-constructed one (Kind::None) is not searched.
struct ParamSearch {
  enum class Kind { None, Range, Choices };
  Kind kind = Kind::None;
  double low = 0;
  double high = 0;
  bool log = false;
  std::vector<std::string> choices;  // Kind::Choices: values of a text parameter, or "false" and "true"

  /// [low, high] of a real or integer parameter (integers: whole bounds); log: log-uniform, low > 0.
  static ParamSearch range(double low, double high, bool log = false);
  /// Of a text parameter: these of its choices (empty: every choice); of a flag: false and true (empty).
  static ParamSearch among(std::vector<std::string> choices = {});
};

struct ParamDecl {
  enum class Type { Real, Int, Bool, String };
  std::string name;
  Type type = Type::Real;
  std::string default_value;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  // for strings
  std::string doc;
  ParamSearch search;  // Kind::None: not searched by `auvlab tune`

  static ParamDecl real(std::string name, double def, double lo, double hi, std::string doc);
  static ParamDecl integer(std::string name, long def, long lo, long hi, std::string doc);
  static ParamDecl flag(std::string name, bool def, std::string doc);
  static ParamDecl text(std::string name, std::string def, std::vector<std::string> choices, std::string doc);
  const char* typeName() const;

  bool isSearched() const { return search.kind != ParamSearch::Kind::None; }
  /// This declaration searched in `space`. Throws std::logic_error (naming the parameter) when the space
  /// does not fit the parameter: a range of a text or flag parameter or choices of a number, a range
  /// outside [min, max] or empty, log with low <= 0, fractional bounds of an integer, choices the
  /// parameter does not accept or fewer than two, or a default outside the space (the default is
  /// always one of the values searched).
  ParamDecl searched(ParamSearch space) const;
  /// ParamDecl::real(...).searched(1e-5, 1e-3, /*log=*/true): a numeric parameter over [low, high].
  ParamDecl searched(double low, double high, bool log = false) const;
  /// A text parameter over `choices` (empty: all of its own), a flag over false and true.
  ParamDecl searchedAmong(std::vector<std::string> choices = {}) const;
};

/// `decls` with the named parameters searched in the spaces given (ParamDecl::searched's checks).
/// Throws std::logic_error naming a parameter that is not declared or is given twice.
std::vector<ParamDecl> withSearch(std::vector<ParamDecl> decls,
                                  const std::vector<std::pair<std::string, ParamSearch>>& spaces);

/// A value as written in a file, with where it was written.
struct ParamValue {
  std::string key;
  std::string value;
  SourceLocation where;
};

/// Resolved parameter values: every declared name has a value (given or default), as written (values())
/// and, for a real or integer parameter, as the number it was converted to once, when the set was made:
/// reading one converts nothing.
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
  std::map<std::string, double> numbers_;  // the real and integer parameters' values
};

}  // namespace auvlab
