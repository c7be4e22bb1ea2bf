#include "auvlab/app/experiment_status.h"

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "auvlab/app/experiment.h"
#include "auvlab/app/slurm_backend.h"
#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"
#include "auvlab/run/run_lock.h"
#include "json_record.h"

namespace auvlab {
namespace fs = std::filesystem;

const char* cellStateName(CellState state) {
  switch (state) {
    case CellState::Done:
      return "done";
    case CellState::Running:
      return "running";
    case CellState::Queued:
      return "queued";
    case CellState::Failed:
      return "failed";
    case CellState::Pending:
      return "pending";
  }
  return "?";
}

namespace {
/// Each cell of the grid record `grid` (DIR/experiment.json) with its state, from its folder in `root`
/// and the Slurm tasks that run it.
std::vector<CellStatus> cellStates(const fs::path& root, const nlohmann::json& grid,
                                   const std::map<std::string, SlurmTaskState>& tasks) {
  std::vector<CellStatus> out;
  for (const auto& cell : grid["cells"]) {
    CellStatus st;
    st.id = cell.at("id");
    const fs::path dir = root / cell.at("dir").get<std::string>();
    const auto task = tasks.find(st.id);
    const SlurmTaskState slurm = task == tasks.end() ? SlurmTaskState{} : task->second;
    if (fs::exists(dir / "cell.json")) {
      st.state = CellState::Done;
    } else if (const long pid = RunDirectoryLock::holder(dir); pid != 0 || slurm.running()) {
      st.state = CellState::Running;
      if (pid > 0) st.detail = "pid " + std::to_string(pid);
    } else if (slurm.queued()) {
      st.state = CellState::Queued;
    } else if (fs::exists(dir / "failed.json")) {
      const nlohmann::json f = readJsonRecord(dir / "failed.json");
      st.state = CellState::Failed;
      st.detail = usingRecord(dir / "failed.json", [&] {
        return std::string(f.value("stage", "?")) + " exited with " +
               std::to_string(f.value("exit_code", -1)) + ", log " + f.value("log", "?");
      });
    } else if (!slurm.state.empty() && slurm.state != "COMPLETED") {
      st.state = CellState::Failed;  // ended in Slurm without a word of its own (killed, out of memory)
      st.detail = "slurm " + slurm.state + ", log " + slurm.log;
    }
    if (st.state != CellState::Done) {
      const CellProgress progress =
          cellProgress(dir.string(), cell.value("learner", false), cell.value("train_episodes", 0),
                       grid.value("eval_episodes", 0));
      if (progress.started) st.progress = progress.text();
    }
    if (!slurm.job.empty() && st.state != CellState::Done && st.state != CellState::Failed) {
      std::string where = "slurm " + slurm.job;
      if (!slurm.reason.empty()) where += " (" + slurm.reason + ")";
      st.detail = st.detail.empty() ? where : st.detail + ", " + where;
    }
    out.push_back(st);
  }
  return out;
}
}  // namespace

std::vector<CellStatus> experimentStatus(const std::string& out_dir) {
  const fs::path root(out_dir), manifest = root / "experiment.json";
  if (!fs::exists(manifest))
    throw ConfigError(SourceLocation{out_dir, 0, 0},
                      "not an experiment directory (no experiment.json; `auvlab experiment FILE --out DIR` "
                      "writes it)");
  const nlohmann::json grid = readJsonRecord(manifest);
  if (!grid.is_object() || !grid.contains("cells") || !grid["cells"].is_array())
    throw ConfigError(SourceLocation{manifest.string(), 0, 0}, "not a grid (no list of cells)");
  const auto tasks = slurmTaskStates(out_dir);
  return usingRecord(manifest, [&] { return cellStates(root, grid, tasks); });
}

std::string formatExperimentStatus(const std::string& out_dir, const std::vector<CellStatus>& cells,
                                   bool json) {
  std::map<std::string, int> counts;
  for (const char* s : {"done", "running", "queued", "failed", "pending"}) counts[s] = 0;
  for (const auto& c : cells) ++counts[cellStateName(c.state)];
  if (json) {
    nlohmann::json j = {{"dir", out_dir}, {"counts", counts}, {"cells", nlohmann::json::array()}};
    for (const auto& c : cells)
      j["cells"].push_back(
          {{"id", c.id}, {"state", cellStateName(c.state)}, {"progress", c.progress}, {"detail", c.detail}});
    return j.dump(2) + "\n";
  }
  std::size_t width = 4;
  for (const auto& c : cells) width = std::max(width, c.id.size());
  std::ostringstream s;
  s << out_dir << ": " << cells.size() << " cells: " << counts["done"] << " done, " << counts["running"]
    << " running, " << counts["queued"] << " queued, " << counts["pending"] << " pending, "
    << counts["failed"] << " failed\n";
  for (const auto& c : cells) {
    s << "  " << c.id << std::string(width - c.id.size() + 2, ' ') << cellStateName(c.state);
    if (!c.progress.empty()) s << "  " << c.progress;
    if (!c.detail.empty()) s << "  " << c.detail;
    s << "\n";
  }
  return s.str();
}

}  // namespace auvlab
