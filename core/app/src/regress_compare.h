#pragma once
// The comparing half of `auvlab regress` (app/regress.h): a case's rerun against its expectations and
// its record, the identities a record keeps, and the JUnit XML a CI system reads. Internal to the core.
//
// Thread safety: free functions over files; no shared state.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "auvlab/app/regress.h"

namespace auvlab {

/// What a check found of one case: every expectation that failed, and notes (identity differences).
struct CaseVerdict {
  std::string name;
  std::vector<RegressionFinding> findings;
  std::vector<std::string> notes;
  bool ok() const { return findings.empty(); }
};

/// The `auvlab run` arguments of a case (without the executable), into `out_dir`, episodes
/// [first_episode, episodes).
std::vector<std::string> caseRunArgs(const RegressionCase& c, const std::vector<std::string>& plugins,
                                     const std::string& out_dir, int first_episode, int episodes);

/// What a record keeps of a case: its definition (the scene relative to the suite file) and the identity
/// of what played its agent.
nlohmann::json caseRecord(const RegressionCase& c, const RegressionSuite& suite,
                          const PluginRegistry& registry);

/// DIR/record.json; ConfigError naming it when it is missing (must_exist) or not a record.
nlohmann::json readRecord(const std::filesystem::path& dir, bool must_exist);
/// This binary: its revision and plugin ABI tag.
nlohmann::json binaryIdentity();
/// The plugin that plays a case's agent (alias, library, version, the library file's checksum), or its
/// checkpoint's manifest checksum.
nlohmann::json agentIdentity(const RegressionCase& c, const PluginRegistry& registry);

/// The expectations that need no record (limits on a run's own episodes) of one case run into
/// RUNS/cases/<name>/; the replay commands of its findings write under WORK.
CaseVerdict judgeLimits(const RegressionCase& c, const std::filesystem::path& runs,
                        const std::filesystem::path& work, const RegressOptions& options);

/// The verdict of one case rerun into WORK/cases/<name>/ against RECORD/cases/<name>/.
CaseVerdict judgeCase(const RegressionCase& c, const RegressionSuite& suite, const nlohmann::json& record,
                      const std::filesystem::path& record_dir, const std::filesystem::path& work,
                      const RegressOptions& options, const PluginRegistry& registry);

void printVerdict(const CaseVerdict& v, std::ostream& out);
/// One <testsuite> with a <testcase> per case, a <failure> per failing one (JUnit XML, as ctest,
/// Jenkins and GitLab read it).
std::string junitXml(const RegressionSuite& suite, const std::vector<CaseVerdict>& verdicts);

}  // namespace auvlab
