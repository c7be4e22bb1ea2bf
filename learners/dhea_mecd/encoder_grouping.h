#pragma once
// Which observation columns each of the four DHEA encoders reads (paper Sec. 5.1 Step 2, the semantic
// decomposition s = [s_sp; s_mot; s_bar; s_noise]).
//
// The observation presets are ours (the paper's Appendix lists no features) and put in s_sp what Sec. 5.1
// names there: the AUV's position, the targets' positions and distances, the capture indicator. With
// every one of them in the space encoder, DHEA-MECD learned nothing on the 36-feature preset (0% success
// after 450 episodes, docs/dhea-mecd.md); with s_sp reduced to the nearest target's bearing and the
// other space features read by the barrier encoder, 52-62%. `space_group` chooses.
//
// Thread safety: pure functions of their arguments.

#include <array>
#include <cstdint>
#include <vector>

#include "auvlab/env/observation.h"
#include "dhea_params.h"

namespace auvlab::dhea {

/// The encoders' inputs: the sizes of s_sp, s_mot, s_bar and s_noise and, when the encoders do not read
/// the observation in its own order, its columns in the encoders' order (`order` empty: as given).
struct EncoderGrouping {
  std::array<int, 4> sizes{};
  std::vector<int64_t> order;
};

/// SpaceGroup::Preset: the layout's own groups. SpaceGroup::Bearing: s_sp keeps only the nearest target's
/// body-frame bearing (tgt1_bx, tgt1_by, tgt1_bz); the layout's other space features follow the barrier
/// group's own, in the layout's order. Throws ConfigError when Bearing finds no bearing in s_sp.
EncoderGrouping encoderGrouping(const ObservationLayout& layout, SpaceGroup mode);

}  // namespace auvlab::dhea
