#pragma once
// The describe() dialect, one for scene keys and plugin parameters. A struct's fields are listed once,
// in a `describe(V& v, T& value)` function template; visitors read them, write them and list them for
// the reference docs, so reader, writer and docs cannot drift apart. The scene's visitors are in
// config/schema.h (YAML with FILE:LINE:COL errors), a plugin's in plugin_api/typed_params.h (declared
// parameters and a checked ParamSet). Both speak this vocabulary:
//
//   template <class V> void describe(V& v, MyConfig& c) {
//     v.field("mass_kg", c.mass_kg, {.min = 0.1, .max = 1e4, .unit = "kg", .doc = "dry mass"});
//     v.field("simplify", c.simplify, {.doc = "shortcut the path"});  // a flag
//     enumField(v, "target_update", c.target_update, targetUpdateNames(), {.doc = "how targets follow"});
//     v.check(c.top_k <= c.experts, "top_k", "must not exceed experts");  // a check across fields
//     describe(v, c.schedule);  // a nested struct's fields, at this level
//   }
//
// field() takes a number (double or integer), a bool, a string (its accepted values in .choices) and,
// for scene keys, vectors, points and parameter maps; an enum is a field of its spelling (enumField, with
// the spellings of an EnumNames table). Scene structs also nest: v.section(key, sub) and v.list(key,
// items) open a mapping or a list of mappings. Plugin parameters are one flat set: a nested struct is
// listed by calling its describe() (as above); the Spec entries only a scene key holds (.required,
// .path, .exclusive_min, .at) are refused when the parameters are declared.
//
// Thread safety: stateless functions; a visitor is used by one thread.

#include <limits>
#include <string>
#include <vector>

#include "auvlab/common/enum_names.h"
#include "auvlab/common/error.h"

namespace auvlab {

/// What a field accepts. Ranges apply to numbers and to every component of vectors.
struct Spec {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  const char* unit = "";
  const char* doc = "";
  std::vector<std::string> choices = {};  // for strings: the accepted values
  bool required = false;
  bool path = false;             // a file path: resolved against the file that wrote it, must exist
  bool exclusive_min = false;    // min itself is not allowed (for "> 0")
  SourceLocation* at = nullptr;  // the reader records here where the key was read (for later checks)
};

/// An enumerated field: the visitor reads and writes its spelling (a string restricted to the table's
/// spellings, so a wrong one is an error naming the choices), the struct holds the enum.
template <class V, class E>
void enumField(V& v, const char* key, E& value, const EnumNames<E>& names, Spec spec = {}) {
  std::string spelling = nameOf(value, names);
  spec.choices = spellings(names);
  v.field(key, spelling, spec);
  if (v.reading() && !valueOf(spelling, names, value))  // readers check choices first: a visitor's bug
    throw ConfigError("'" + std::string(key) + "': '" + spelling + "' is not one of its choices");
}

}  // namespace auvlab
