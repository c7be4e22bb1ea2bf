#pragma once
// Errors that reach the user. A ConfigError names the file, line and column of the offending entry and
// maps to exit code 2 in the command line; anything else that escapes is an internal error (exit 1).

#include <stdexcept>
#include <string>

namespace auvlab {

/// A place in an input file. Lines and columns are 1-based, as editors show them; 0 means "unknown".
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;

  /// "FILE:LINE:COL", or just FILE where the position is unknown.
  std::string str() const;
};

/// Bad input from a user: a scene or experiment file, a command-line value, a missing plugin.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(SourceLocation where, const std::string& message);
  explicit ConfigError(const std::string& message);  // where the input has no file (command line)

  const SourceLocation& where() const { return where_; }
  /// The message without the location prefix.
  const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

/// The command line's exit codes, the one place they are defined (docs/scenes.md lists them too).
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternalError = 1;  // a bug: anything not foreseen as a user's mistake
inline constexpr int kExitBadInput = 2;       // bad input, the message names file, line and field
inline constexpr int kExitNoSolution = 3;     // `plan`: the planner found no path within its time
inline constexpr int kExitCellsFailed = 4;    // `experiment`: a cell failed (its log is named); rerun resumes
inline constexpr int kExitInterrupted = 5;    // stopped by SIGTERM/SIGINT at a safe point; --resume continues
inline constexpr int kExitRegression = 6;     // `regress --check`: a case regressed (its message names it)

/// A job stopped by a stop signal (common/stop_signal.h) after leaving a resumable state on disk.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace auvlab
