// The plugin API as the ABI tag sees it: the installed headers (core/CMakeLists.txt's
// AUVLAB_PUBLIC_HEADERS) are closed under #include, leave TrackingEnv out, and are exactly what the tag
// hashes (cmake/AuvlabAbiTag.cmake), so a private change to TrackingEnv keeps every plugin's tag; a
// learner plugin's headers reach neither the environment nor the world.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "auvlab/plugin_api/registry.h"  // AUVLAB_ABI_HEADERS_SHA256 (generated abi_tag.h)
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;
namespace fs = std::filesystem;

namespace {
/// The core layers' include roots (core/LAYER/include), lowest layer first.
std::vector<fs::path> includeDirs() {
  std::istringstream in(AUVLAB_CORE_INCLUDE_DIR_LIST);
  std::vector<fs::path> out;
  for (std::string dir; in >> dir;) out.emplace_back(dir);
  return out;
}
const std::vector<fs::path> kIncludeDirs = includeDirs();

/// Where `header` ("auvlab/env/observation.h") is among `roots`; empty when in none.
fs::path headerPath(const std::vector<fs::path>& roots, const std::string& header) {
  for (const auto& root : roots)
    if (fs::exists(root / header)) return root / header;
  return {};
}
const std::string kGenerated = "auvlab/plugin_api/abi_tag.h";  // written by the build, not in the source

std::vector<std::string> publicHeaders() {
  std::istringstream in(AUVLAB_PUBLIC_HEADER_LIST);
  std::vector<std::string> out;
  for (std::string h; in >> h;) out.push_back(h);
  return out;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The auvlab headers `header` includes directly (#include "auvlab/...").
std::vector<std::string> directIncludes(const std::string& header) {
  static const std::regex include(R"re(^\s*#\s*include\s+"(auvlab/[^"]+)")re");
  std::vector<std::string> out;
  std::istringstream in(readFile(headerPath(kIncludeDirs, header)));
  for (std::string line; std::getline(in, line);)
    if (std::smatch m; std::regex_search(line, m, include)) out.push_back(m[1]);
  return out;
}

/// `roots` and every auvlab header they include, transitively (the generated tag header is a leaf).
std::set<std::string> includeClosure(const std::vector<std::string>& roots) {
  std::set<std::string> seen;
  std::vector<std::string> todo = roots;
  while (!todo.empty()) {
    const std::string h = todo.back();
    todo.pop_back();
    if (!seen.insert(h).second || h == kGenerated) continue;
    EXPECT_FALSE(headerPath(kIncludeDirs, h).empty()) << h << " is included but in no core/LAYER/include";
    for (const auto& next : directIncludes(h)) todo.push_back(next);
  }
  return seen;
}

/// The header hash cmake/AuvlabAbiTag.cmake computes for the public headers under the roots `include_dirs`.
std::string abiHash(const std::vector<fs::path>& include_dirs, const fs::path& work) {
  std::string list;
  for (const auto& h : publicHeaders()) list += (list.empty() ? "" : ";") + h;
  std::string dirs;
  for (const auto& d : include_dirs) dirs += (dirs.empty() ? "" : ";") + d.string();
  const fs::path out = work / "abi_tag.h";
  fs::remove(out);
  const std::string command = std::string("'") + AUVLAB_CMAKE_COMMAND + "' '-DINCLUDE_DIRS=" + dirs +
                              "' '-DHEADERS=" + list + "' -DVERSION=0 -DOUT='" + out.string() + "' -P '" +
                              sourcePath("cmake/AuvlabAbiTag.cmake") + "'";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  std::smatch m;
  const std::string text = readFile(out);
  if (!std::regex_search(text, m, std::regex(R"re(AUVLAB_ABI_HEADERS_SHA256 "([0-9a-f]+)")re"))) return "";
  return m[1];
}

/// Inserts `line` after the first occurrence of `anchor` in `file`; fails the test when it is absent.
void insertAfter(const fs::path& file, const std::string& anchor, const std::string& line) {
  std::string text = readFile(file);
  const auto at = text.find(anchor);
  ASSERT_NE(at, std::string::npos) << anchor << " not in " << file;
  text.insert(at + anchor.size(), "\n" + line);
  std::ofstream(file) << text;
}
}  // namespace

TEST(PluginAbi, ThePublicHeadersAreClosedUnderIncludeAndLeaveTrackingEnvOut) {
  const std::vector<std::string> listed = publicHeaders();
  const std::set<std::string> installed(listed.begin(), listed.end());
  std::set<std::string> closure = includeClosure(listed);
  closure.erase(kGenerated);
  EXPECT_EQ(closure, installed) << "an installed header includes one that is not installed";
  for (const char* privileged :
       {"auvlab/env/tracking_env.h", "auvlab/execution/execution_layer.h", "auvlab/world/targets.h"})
    EXPECT_EQ(installed.count(privileged), 0u) << privileged << " is part of the plugin API";
}

TEST(PluginAbi, TheTagHashesExactlyThePublicHeaders) {
  const fs::path work = tempDir("abi_exact");
  EXPECT_EQ(abiHash(kIncludeDirs, work), AUVLAB_ABI_HEADERS_SHA256);
  fs::remove_all(work);
}

TEST(PluginAbi, APrivateChangeToTrackingEnvKeepsTheTagWhileALearnerApiChangeChangesIt) {
  const fs::path work = tempDir("abi_change");
  std::vector<fs::path> copy;
  fs::create_directories(work / "include");
  for (const auto& root : kIncludeDirs) {
    copy.push_back(work / "include" / root.parent_path().filename());
    fs::copy(root, copy.back(), fs::copy_options::recursive);
  }
  const std::string before = abiHash(copy, work);
  ASSERT_FALSE(before.empty());

  insertAfter(headerPath(copy, "auvlab/env/tracking_env.h"), "bool done_ = true;",
              "  int a_private_member_added_ = 0;");
  EXPECT_EQ(abiHash(copy, work), before) << "a private change to TrackingEnv changed the plugin ABI tag";

  insertAfter(headerPath(copy, "auvlab/plugin_api/learner.h"),
              "class Learner {\n public:", "  virtual void aMethodAdded() {}");
  EXPECT_NE(abiHash(copy, work), before) << "a change to the learner interface kept the tag";
  fs::remove_all(work);
}

TEST(PluginAbi, ALearnerPluginsHeadersReachNeitherTheEnvironmentNorTheWorld) {
  // What a learner plugin includes: its interface and the registration macro (learners/*/plugin.cpp).
  const std::set<std::string> reached =
      includeClosure({"auvlab/plugin_api/learner.h", "auvlab/plugin_api/registry.h"});
  for (const auto& h : reached) {
    EXPECT_NE(h.rfind("auvlab/world/", 0), 0u) << h << " (the world) is reachable from the learner API";
    EXPECT_NE(h.rfind("auvlab/scene/", 0), 0u) << h << " (the scene) is reachable from the learner API";
    EXPECT_NE(h.rfind("auvlab/agents/", 0), 0u)
        << h << " (the agents' view) is reachable from the learner API";
    EXPECT_TRUE(h == "auvlab/env/observation.h" || h.rfind("auvlab/env/", 0) != 0)
        << h << " (the environment) is reachable from the learner API";
  }
  EXPECT_EQ(reached.count("auvlab/execution/hybrid_action.h"), 1u);
}
