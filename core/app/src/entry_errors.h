#pragma once
// An error the scene loader or the registry raises about a value a file's entry gave (a suite's case, an
// experiment's scene or agent), thrown again at that entry: the loader reads the entry's `set:` values as
// `--set KEY=VALUE` overrides, so its error names the override, not the file and line that wrote it.
//
// Thread safety: a free function over its arguments.

#include <string>
#include <utility>
#include <vector>

#include "auvlab/common/error.h"
#include "auvlab/config/params.h"

namespace auvlab {

/// A list of an entry's values and the key prefix they were given the loader with ("" for scene keys,
/// "agent.params." for an agent's parameters).
using EntryValues = std::pair<std::string, const std::vector<ParamValue>*>;

/// Throws `e` again as the entry's: at the value of `lists` its override names ("WHAT: KEY = VALUE:
/// message"); an error inside another file (the scene, a checkpoint's manifest) where it is, saying which
/// entry read it (`entry_at`); any other at `fallback`, prefixed by WHAT.
[[noreturn]] inline void rethrowAtEntry(const ConfigError& e, const std::vector<EntryValues>& lists,
                                        const std::string& what, const SourceLocation& entry_at,
                                        const SourceLocation& fallback) {
  const std::string& from = e.where().file;
  for (const auto& [prefix, values] : lists)
    for (const ParamValue& p : *values)
      if (from == "--set " + prefix + p.key + "=" + p.value)
        throw ConfigError(p.where, what + ": " + p.key + " = " + p.value + ": " + e.message());
  if (!from.empty() && from.rfind("--", 0) != 0)
    throw ConfigError(e.where(), e.message() + " (read for " + what + " at " + entry_at.str() + ")");
  throw ConfigError(fallback, what + ": " + e.message());
}

}  // namespace auvlab
