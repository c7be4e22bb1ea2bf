#include "auvlab/run/run_directory.h"

#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"

namespace auvlab {
namespace fs = std::filesystem;

RunDirectory::RunDirectory(const fs::path& dir, Open open) : dir_(dir), lock_(dir), open_(std::move(open)) {
  const fs::path csv = episodesCsv();
  if (!fs::exists(csv) || open_.overwrite) return;
  if (!open_.resume)
    throw ConfigError(SourceLocation{csv.string(), 0, 0},
                      "the run directory already holds a " + open_.kind + " job's results; pass --resume" +
                          (open_.kind == "run" ? " to continue it or --overwrite" : " to continue it"));
  if (readTextFile(identityFile().string()) != open_.identity)
    throw ConfigError(SourceLocation{(dir_ / "config.yaml").string(), 0, 0},
                      "--resume: scene, agent, seed or overrides differ from the run being resumed");
  resuming_ = true;
}

void RunDirectory::writeConfig(const std::string& config_yaml) const {
  writeFileAtomic((dir_ / "config.yaml").string(), config_yaml);
  writeFileAtomic(identityFile().string(), open_.identity);
}

void RunDirectory::write(const std::string& name, const std::string& content) const {
  writeFileAtomic((dir_ / name).string(), content);
}

}  // namespace auvlab
