#include "encoder_grouping.h"

#include <algorithm>
#include <numeric>

#include "auvlab/common/error.h"

namespace auvlab::dhea {
namespace {
bool isTargetBearing(Feature f) {
  return f == Feature::T1Bx || f == Feature::T1By || f == Feature::T1Bz;
}

/// The columns of group g of the layout, in order.
std::vector<int64_t> columnsOf(const ObservationLayout& layout, FeatureGroup g) {
  const auto k = static_cast<std::size_t>(g);
  std::vector<int64_t> columns(static_cast<std::size_t>(layout.size[k]));
  std::iota(columns.begin(), columns.end(), layout.offset[k]);
  return columns;
}
}  // namespace

EncoderGrouping encoderGrouping(const ObservationLayout& layout, SpaceGroup mode) {
  EncoderGrouping out;
  out.sizes = layout.size;
  if (mode == SpaceGroup::Preset) return out;
  std::vector<int64_t> space, moved;
  for (int64_t column : columnsOf(layout, FeatureGroup::Space))
    (isTargetBearing(layout.features[static_cast<std::size_t>(column)]) ? space : moved).push_back(column);
  if (space.empty())
    throw ConfigError(
        "dhea_mecd: space_group bearing needs tgt1_bx, tgt1_by or tgt1_bz in the observation's "
        "space group; this layout has none (space_group: preset reads the layout's groups)");
  if (moved.empty()) return out;  // the layout's order already (the 9 preset)
  std::vector<int64_t> order = space;
  for (FeatureGroup g : {FeatureGroup::Motion, FeatureGroup::Barrier}) {
    const std::vector<int64_t> columns = columnsOf(layout, g);
    order.insert(order.end(), columns.begin(), columns.end());
  }
  order.insert(order.end(), moved.begin(), moved.end());
  const std::vector<int64_t> noise = columnsOf(layout, FeatureGroup::Noise);
  order.insert(order.end(), noise.begin(), noise.end());
  out.sizes[0] = static_cast<int>(space.size());
  out.sizes[2] += static_cast<int>(moved.size());
  out.order = std::move(order);
  return out;
}

}  // namespace auvlab::dhea
