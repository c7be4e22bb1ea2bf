#pragma once
// Records the application layer reads back (experiment.json, failed.json, submissions.json, summaries):
// a damaged one (cut off, edited by hand) is bad input naming the file, not an internal error.
//
// Thread safety: a free function over one file.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"

namespace auvlab {

/// FILE parsed as JSON; `empty` when the file is empty. ConfigError naming FILE when it is not JSON.
inline nlohmann::json readJsonRecord(const std::filesystem::path& file, nlohmann::json empty = nullptr) {
  const std::string text = readTextFile(file.string());
  if (text.empty() && !empty.is_null()) return empty;
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded())
    throw ConfigError(SourceLocation{file.string(), 0, 0}, "is not JSON (cut off, or edited by hand?)");
  return j;
}

/// `use()` of a record read back, where a record of the wrong shape (a key missing, text where a number
/// was written, a list where a mapping was) is ConfigError naming FILE rather than nlohmann's internal
/// error: the records are files in a shared directory, as editable as any input.
template <class Use>
auto usingRecord(const std::filesystem::path& file, Use&& use) -> decltype(use()) {
  try {
    return use();
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(SourceLocation{file.string(), 0, 0},
                      std::string("is not of the shape auvlab writes (edited by hand?): ") + e.what());
  }
}

}  // namespace auvlab
