#include "auvlab/app/report.h"

#include <filesystem>

#include "auvlab/common/error.h"
#include "auvlab/common/install_layout.h"
#include "auvlab/common/process.h"

namespace auvlab {
namespace fs = std::filesystem;

std::string reportScript() {
  if (const char* env = std::getenv("AUVLAB_REPORT_SCRIPT")) return env;
  const fs::path script = fs::path(dataDir()) / "report" / "auvlab_report.py";
  if (fs::exists(script)) return script.string();
  throw std::runtime_error("report: " + script.string() + " not found (set AUVLAB_REPORT_SCRIPT)");
}

std::string auvlabBinary() {
  const fs::path self = selfExecutable();
  if (self.filename() == "auvlab") return self.string();
  // Called from another program (the Python module): the binary of the same build or installed tree.
  return (fs::path(coreLibraryDir()).parent_path() / "bin" / "auvlab").string();
}

void writeReport(const ReportOptions& o) {
  const fs::path grid = fs::path(o.experiment_dir) / "experiment.json";
  if (!fs::exists(grid))
    throw ConfigError(SourceLocation{grid.string(), 0, 0},
                      "not an experiment directory (run `auvlab experiment FILE --out DIR` first)");
  // The script asks this binary for the trajectory views' data (`auvlab view --json`).
  const std::vector<std::string> argv{o.python, reportScript(), o.experiment_dir};
  const int rc = runAttached(argv, {"AUVLAB_BINARY=" + auvlabBinary()});
  // Exit 2: an input the script reads (a cell's records, through `auvlab view`) was refused and the
  // refusal, naming its file, is already printed; the previous report is left as it was.
  if (rc == kExitBadInput)
    throw ConfigError(
        SourceLocation{o.experiment_dir, 0, 0},
        "report not written (a cell's record was refused, above); the previous report is unchanged");
  if (rc != 0)
    throw std::runtime_error("report: " + o.python + " " + reportScript() + " " + o.experiment_dir +
                             " failed (exit " + std::to_string(rc) + ")");
}

}  // namespace auvlab
