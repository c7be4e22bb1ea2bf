#pragma once
// Typed plugin parameters. A plugin lists its parameters once, in a `describe(V& v, P& p)` function
// template over its parameter struct, as the scene structs are listed (config/schema.h). The one list
// gives both the declarations the registry checks values against (names, types, ranges; the defaults
// are the fields of a default struct) and the struct filled from a checked ParamSet. A plugin parses
// its parameters once, when it is built, and reads fields afterwards: no lookup by name, no string
// comparison inside an update.
//
//   template <class V> void describe(V& v, MyParams& p) {
//     v.field("gamma", p.gamma, {0.0, 0.9999, "discount factor"});
//     v.choice("target_update", p.target_update, {{"soft", Target::Soft}, {"hard", Target::Hard}}, "...");
//     v.flag("hold_maneuver", p.hold_maneuver, "a fifth maneuver");
//   }
//   std::vector<ParamDecl> decls = declareParams(MyParams{});  // defaults from the struct
//   MyParams p = readParams(param_set, MyParams{});            // every field from the checked set
//
// Thread safety: stateless functions; the visitors are used by one thread.

#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "auvlab/common/enum_names.h"
#include "auvlab/plugin_api/params.h"

namespace auvlab {

/// The accepted range of a numeric parameter and what it means.
struct ParamRange {
  double min;
  double max;
  const char* doc;
};

/// The spellings of an enumerated parameter, in the order the docs list them.
template <class E>
using ParamChoices = EnumNames<E>;

/// Lists the declarations, taking each default from the struct it visits.
class ParamDeclarer {
 public:
  void field(const char* name, double& value, const ParamRange& r) {
    decls.push_back(ParamDecl::real(name, value, r.min, r.max, r.doc));
  }
  template <class I, std::enable_if_t<std::is_integral_v<I>, int> = 0>
  void field(const char* name, I& value, const ParamRange& r) {
    decls.push_back(ParamDecl::integer(name, static_cast<long>(value), static_cast<long>(r.min),
                                       static_cast<long>(r.max), r.doc));
  }
  void flag(const char* name, bool& value, const char* doc) {
    decls.push_back(ParamDecl::flag(name, value, doc));
  }
  template <class E>
  void choice(const char* name, E& value, const ParamChoices<E>& choices, const char* doc) {
    decls.push_back(ParamDecl::text(name, nameOf(value, choices), spellings(choices), doc));
  }
  std::vector<ParamDecl> decls;
};

/// Fills the struct from a ParamSet that was checked against the declarations.
class ParamReader {
 public:
  explicit ParamReader(const ParamSet& set) : set_(set) {}
  void field(const char* name, double& value, const ParamRange&) { value = set_.real(name); }
  template <class I, std::enable_if_t<std::is_integral_v<I>, int> = 0>
  void field(const char* name, I& value, const ParamRange&) {
    value = static_cast<I>(set_.integer(name));
  }
  void flag(const char* name, bool& value, const char*) { value = set_.flag(name); }
  template <class E>
  void choice(const char* name, E& value, const ParamChoices<E>& choices, const char*) {
    const std::string& given = set_.text(name);
    if (!valueOf(given, choices, value))
      throw ConfigError("parameter '" + std::string(name) + "': '" + given + "' is not one of its choices");
  }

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
