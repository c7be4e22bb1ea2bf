#pragma once
// Learner files written with every write checked. Torch writes its archives here to memory first and
// the bytes are then written to the file: torch's zip writer, given a file name, throws from a
// destructor when a write fails (a full disk), which ends the process instead of reaching the caller.
//
// Thread safety: free functions; one writer per file.

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace auvlab::learning {

/// Writes `bytes` to `file`: std::runtime_error naming the file and the system's reason when any part
/// of it fails.
inline void writeCheckedFile(const std::string& file, const std::string& bytes) {
  errno = 0;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (out) out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (out) out.close();
  if (!out)
    throw std::runtime_error("cannot write " + file +
                             (errno ? std::string(": ") + std::strerror(errno) : ""));
}

/// `save(stream)` into memory, then the bytes to `file` (writeCheckedFile).
template <class Save>
void saveCheckedFile(const std::string& file, Save&& save) {
  std::ostringstream bytes(std::ios::binary);
  save(bytes);
  writeCheckedFile(file, bytes.str());
}

}  // namespace auvlab::learning
