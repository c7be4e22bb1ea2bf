#include "auvlab/run/experiment_status.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"
#include "auvlab/run/run_lock.h"
#include "auvlab/run/slurm_backend.h"

namespace auvlab {
namespace fs = std::filesystem;

namespace {
int tableRows(const fs::path& csv) {
  std::ifstream in(csv);
  int n = -1;  // the header
  for (std::string line; std::getline(in, line);) ++n;
  return std::max(n, 0);
}

/// "train 40/60" or "eval 12/20" from the stage folders; empty before the first row.
std::string progressOf(const fs::path& dir, const nlohmann::json& cell, int eval_episodes) {
  const fs::path eval = dir / "eval" / "episodes.csv", train = dir / "train" / "episodes.csv";
  if (fs::exists(eval))
    return "eval " + std::to_string(tableRows(eval)) + "/" + std::to_string(eval_episodes);
  if (fs::exists(train))
    return "train " + std::to_string(tableRows(train)) + "/" +
           std::to_string(cell.value("train_episodes", 0));
  return "";
}
}  // namespace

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

std::vector<CellStatus> experimentStatus(const std::string& out_dir) {
  const fs::path root(out_dir), manifest = root / "experiment.json";
  if (!fs::exists(manifest))
    throw ConfigError(SourceLocation{out_dir, 0, 0},
                      "not an experiment directory (no experiment.json; `auvlab experiment FILE --out DIR` "
                      "writes it)");
  const nlohmann::json grid = nlohmann::json::parse(readTextFile(manifest.string()));
  const auto tasks = slurmTaskStates(out_dir);
  std::vector<CellStatus> out;
  for (const auto& cell : grid["cells"]) {
    CellStatus st;
    st.id = cell["id"];
    const fs::path dir = root / cell["dir"].get<std::string>();
    st.progress = progressOf(dir, cell, grid.value("eval_episodes", 0));
    const auto task = tasks.find(st.id);
    const std::string slurm_state = task == tasks.end() ? "" : task->second.state;
    if (fs::exists(dir / "cell.json")) {
      st.state = CellState::Done;
      st.progress.clear();
    } else if (const long pid = RunDirectoryLock::holder(dir); pid != 0 || slurm_state == "RUNNING") {
      st.state = CellState::Running;
      if (pid > 0) st.detail = "pid " + std::to_string(pid);
    } else if (slurm_state == "PENDING" || slurm_state == "REQUEUED" || slurm_state == "CONFIGURING") {
      st.state = CellState::Queued;
    } else if (fs::exists(dir / "failed.json")) {
      const nlohmann::json f = nlohmann::json::parse(readTextFile((dir / "failed.json").string()));
      st.state = CellState::Failed;
      st.detail = std::string(f.value("stage", "?")) + " exited with " +
                  std::to_string(f.value("exit_code", -1)) + ", log " + f.value("log", "?");
    } else if (!slurm_state.empty() && slurm_state != "COMPLETED") {
      st.state = CellState::Failed;  // ended in Slurm without a word of its own (killed, out of memory)
      st.detail = "slurm " + slurm_state + ", log " + task->second.log;
    }
    if (task != tasks.end() && st.state != CellState::Done && st.state != CellState::Failed) {
      std::string slurm = "slurm " + task->second.job;
      if (!task->second.reason.empty()) slurm += " (" + task->second.reason + ")";
      st.detail = st.detail.empty() ? slurm : st.detail + ", " + slurm;
    }
    out.push_back(st);
  }
  return out;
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
