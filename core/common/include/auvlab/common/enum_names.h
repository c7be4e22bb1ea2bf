#pragma once
// The spellings of an enumerated choice, one table per enum, in the order the docs list them. Scene keys
// and plugin parameters read and write enum fields through it (config/describe.h, enumField), so a
// choice is spelled in one place.
//
// Thread safety: stateless functions over immutable tables.

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace auvlab {

template <class E>
using EnumNames = std::vector<std::pair<const char*, E>>;

/// The spelling of `value` (throws std::logic_error when the table lacks it: a missing table row).
template <class E>
const char* nameOf(E value, const EnumNames<E>& names) {
  for (const auto& [spelling, option] : names)
    if (option == value) return spelling;
  throw std::logic_error("an enum value without a spelling");
}

/// Every spelling, in table order.
template <class E>
std::vector<std::string> spellings(const EnumNames<E>& names) {
  std::vector<std::string> out;
  for (const auto& entry : names) out.emplace_back(entry.first);
  return out;
}

/// The value spelled `given`; false when no row spells it.
template <class E>
bool valueOf(const std::string& given, const EnumNames<E>& names, E& value) {
  for (const auto& [spelling, option] : names)
    if (given == spelling) {
      value = option;
      return true;
    }
  return false;
}

}  // namespace auvlab
