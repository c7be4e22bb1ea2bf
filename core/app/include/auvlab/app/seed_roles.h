#pragma once
// Seeds have roles. A run seed names a stream of episodes (episode i of seed S starts from
// episodeSeed(S, i)) and, for a learner's training, its initialization. Results are reported on
// training seeds and evaluation episodes that nothing was tuned on: tuning and probing (`auvlab tune`,
// scripts/learning-curve.sh) use only run seeds in the tuning range below, for their training and
// their evaluations alike, and an experiment whose training seeds or evaluation seed fall in it is
// refused. The range is documented in docs/experiments.md ("Seeds by role").
//
// Thread safety: constants and pure functions.

#include <cstdint>
#include <string>

namespace auvlab {

/// The run seeds of tuning and probing: training seeds and evaluation seeds alike.
inline constexpr std::uint64_t kTuningSeedFirst = 900000;
inline constexpr std::uint64_t kTuningSeedLast = 999999;

/// The evaluation seed of tuning trials: the episodes every trial of every study is scored on.
inline constexpr std::uint64_t kTuningEvalSeed = 990001;
/// Training seeds of a study's trials: kTuningTrainSeedFirst, +1, ... (one per repeat of a trial).
inline constexpr std::uint64_t kTuningTrainSeedFirst = 900001;

inline constexpr bool isTuningSeed(std::uint64_t seed) {
  return seed >= kTuningSeedFirst && seed <= kTuningSeedLast;
}

/// "[900000, 999999]": the range as the messages and docs print it.
inline std::string tuningSeedRange() {
  return "[" + std::to_string(kTuningSeedFirst) + ", " + std::to_string(kTuningSeedLast) + "]";
}

}  // namespace auvlab
