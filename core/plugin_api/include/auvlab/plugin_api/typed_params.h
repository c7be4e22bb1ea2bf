#pragma once
// Typed plugin parameters: a plugin's visitors of the describe() dialect (config/describe.h), the one
// the scene structs are listed in. A plugin lists its parameters once, in a `describe(V& v, P& p)`
// function template over its parameter struct; the one list gives both the declarations the registry
// checks values against (names, types, ranges, choices; the defaults are the fields of a default struct)
// and the struct filled from a checked ParamSet. A plugin parses its parameters once, when it is built,
// and reads fields afterwards: no lookup by name, no string comparison inside an update.
//
//   template <class V> void describe(V& v, MyParams& p) {
//     v.field("gamma", p.gamma, {.min = 0.0, .max = 0.9999, .doc = "discount factor"});
//     enumField(v, "target_update", p.target_update, targetNames(), {.doc = "how targets follow"});
//     v.field("hold_maneuver", p.hold_maneuver, {.doc = "a fifth maneuver"});
//   }
//   std::vector<ParamDecl> decls = declareParams(MyParams{});  // defaults from the struct
//   MyParams p = readParams(param_set, MyParams{});            // every field from the checked set
//
// A double is a real parameter, an integer an int one (bounds from .min/.max, the type's limits when
// they are not given), a bool a flag, a string text (its accepted values in .choices, none: any text).
// A .unit is shown after the doc ("doc (unit)"); .required, .path, .exclusive_min and .at are scene keys'
// only (a parameter always has its default) and are refused when the parameters are declared.
//
// Thread safety: stateless functions; the visitors are used by one thread.

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "auvlab/config/describe.h"
#include "auvlab/plugin_api/params.h"

namespace auvlab {

/// An integer parameter's type (bool is a flag, not an integer).
template <class I>
inline constexpr bool kIntegerParam = std::is_integral_v<I> && !std::is_same_v<I, bool>;

/// Lists the declarations, taking each default from the struct it visits.
class ParamDeclarer {
 public:
  void field(const char* name, double& value, const Spec& spec = {}) {
    decls.push_back(ParamDecl::real(name, value, spec.min, spec.max, declared(name, spec)));
  }
  template <class I, std::enable_if_t<kIntegerParam<I>, int> = 0>
  void field(const char* name, I& value, const Spec& spec = {}) {
    decls.push_back(ParamDecl::integer(name, static_cast<long>(value), bound(spec.min), bound(spec.max),
                                       declared(name, spec)));
  }
  void field(const char* name, bool& value, const Spec& spec = {}) {
    decls.push_back(ParamDecl::flag(name, value, declared(name, spec)));
  }
  void field(const char* name, std::string& value, const Spec& spec = {}) {
    decls.push_back(ParamDecl::text(name, value, spec.choices, declared(name, spec)));
  }
  void check(bool, const char*, const std::string&) {}
  bool reading() const { return false; }

  std::vector<ParamDecl> decls;

 private:
  /// The doc of a parameter's Spec, its unit appended ("doc (unit)"); std::logic_error naming the
  /// parameter for an entry that only a scene key holds.
  static std::string declared(const char* name, const Spec& spec) {
    if (spec.required || spec.path || spec.exclusive_min || spec.at)
      throw std::logic_error("parameter '" + std::string(name) +
                             "': a plugin parameter has no .required, .path, .exclusive_min or .at");
    return *spec.unit == '\0' ? std::string(spec.doc) : std::string(spec.doc) + " (" + spec.unit + ")";
  }
  /// An integer bound: an infinite one is the type's limit.
  static long bound(double limit) {
    if (std::isinf(limit))
      return limit < 0 ? std::numeric_limits<long>::min() : std::numeric_limits<long>::max();
    return static_cast<long>(limit);
  }
};

/// Fills the struct from a ParamSet that was checked against the declarations.
class ParamReader {
 public:
  explicit ParamReader(const ParamSet& set) : set_(set) {}
  void field(const char* name, double& value, const Spec& = {}) { value = set_.real(name); }
  template <class I, std::enable_if_t<kIntegerParam<I>, int> = 0>
  void field(const char* name, I& value, const Spec& = {}) {
    value = static_cast<I>(set_.integer(name));
  }
  void field(const char* name, bool& value, const Spec& = {}) { value = set_.flag(name); }
  void field(const char* name, std::string& value, const Spec& = {}) { value = set_.text(name); }
  /// A check across parameters: a ConfigError naming `name` when `ok` is false.
  void check(bool ok, const char* name, const std::string& message) {
    if (!ok) throw ConfigError("parameter '" + std::string(name) + "': " + message);
  }
  bool reading() const { return true; }

 private:
  const ParamSet& set_;
};

/// The declarations of P's parameters with `defaults` as their defaults.
template <class P>
std::vector<ParamDecl> declareParams(P defaults) {
  ParamDeclarer declarer;
  describe(declarer, defaults);
  return std::move(declarer.decls);
}

/// P read from a checked ParamSet; fields that describe() does not list keep their value in `base`.
template <class P>
P readParams(const ParamSet& set, P base = {}) {
  ParamReader reader(set);
  describe(reader, base);
  return base;
}

}  // namespace auvlab
