#include "auvlab/run/report.h"

#include <cstdlib>
#include <filesystem>

#include "auvlab/common/error.h"
#include "auvlab/common/install_layout.h"

namespace auvlab {
namespace fs = std::filesystem;

std::string reportScript() {
  if (const char* env = std::getenv("AUVLAB_REPORT_SCRIPT")) return env;
  const fs::path script = fs::path(dataDir()) / "report" / "auvlab_report.py";
  if (fs::exists(script)) return script.string();
  throw std::runtime_error("report: " + script.string() + " not found (set AUVLAB_REPORT_SCRIPT)");
}

namespace {
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

void writeReport(const ReportOptions& o) {
  const fs::path grid = fs::path(o.experiment_dir) / "experiment.json";
  if (!fs::exists(grid))
    throw ConfigError(SourceLocation{grid.string(), 0, 0},
                      "not an experiment directory (run `auvlab experiment FILE --out DIR` first)");
  const std::string cmd = quoted(o.python) + " " + quoted(reportScript()) + " " + quoted(o.experiment_dir);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) throw std::runtime_error("report: " + cmd + " failed (exit " + std::to_string(rc) + ")");
}

}  // namespace auvlab
