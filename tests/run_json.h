#pragma once
// JSON helpers shared by the run-directory tests (experiment runner, Slurm backend).

#include <nlohmann/json.hpp>

namespace auvlab::test {

/// summary.json or cell.json without the fields that measure time, which no two runs share.
inline nlohmann::json withoutTimings(nlohmann::json j) {
  if (j.is_object()) {
    for (const char* key : {"wall_time_s", "env_steps_per_second", "updates_per_second"}) j.erase(key);
    for (auto& [k, v] : j.items()) v = withoutTimings(v);
  }
  return j;
}

}  // namespace auvlab::test
