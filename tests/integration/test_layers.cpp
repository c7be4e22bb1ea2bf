// The layers of core/ as the build and the sources have them (core/CMakeLists.txt, docs/world.md): each
// folder core/LAYER is one layer, lowest first in AUVLAB_LAYER_LIST; every #include "auvlab/FOLDER/..."
// of a layer's headers and sources names its own layer or a lower one, the folders' include graph has no
// cycle, and each core source is compiled with the include roots of its own and lower layers only, so an
// include that points up fails to build.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"

using namespace auvlab::test;
namespace fs = std::filesystem;

namespace {
const fs::path kCore = sourcePath("core");

/// The layers, lowest first (core/CMakeLists.txt's AUVLAB_LAYERS).
std::vector<std::string> layers() {
  std::istringstream in(AUVLAB_LAYER_LIST);
  std::vector<std::string> out;
  for (std::string l; in >> l;) out.push_back(l);
  return out;
}

/// Position in layers(); -1 for a folder that is not a layer.
int rankOf(const std::string& folder) {
  const auto all = layers();
  const auto it = std::find(all.begin(), all.end(), folder);
  return it == all.end() ? -1 : static_cast<int>(it - all.begin());
}

/// One #include "auvlab/FOLDER/..." of a core file.
struct Include {
  std::string from;   // the including file's layer
  std::string to;     // FOLDER
  std::string where;  // core/LAYER/...:LINE
};

/// Every #include "auvlab/FOLDER/..." in the headers and sources of core/.
std::vector<Include> coreIncludes() {
  static const std::regex include(R"re(^\s*#\s*include\s+"auvlab/([A-Za-z0-9_]+)/)re");
  std::vector<Include> out;
  for (const auto& entry : fs::recursive_directory_iterator(kCore)) {
    const auto ext = entry.path().extension();
    if (!entry.is_regular_file() || (ext != ".h" && ext != ".cpp")) continue;
    const fs::path relative = fs::relative(entry.path(), kCore);
    const std::string layer = relative.begin()->string();
    std::ifstream in(entry.path());
    int line_no = 0;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      if (std::smatch m; std::regex_search(line, m, include))
        out.push_back({layer, m[1], "core/" + relative.string() + ":" + std::to_string(line_no)});
    }
  }
  return out;
}

/// Whether the graph `edges` (folder -> folders it includes) has a cycle through `node` (depth-first).
bool cycleFrom(const std::string& node, const std::map<std::string, std::set<std::string>>& edges,
               std::map<std::string, int>& state, std::vector<std::string>& path) {
  state[node] = 1;  // on the path
  path.push_back(node);
  if (const auto it = edges.find(node); it != edges.end())
    for (const auto& next : it->second) {
      if (state[next] == 1) {
        path.push_back(next);
        return true;
      }
      if (state[next] == 0 && cycleFrom(next, edges, state, path)) return true;
    }
  state[node] = 2;  // done, no cycle through it
  path.pop_back();
  return false;
}
}  // namespace

TEST(Layers, EveryFolderOfCoreIsALayerAndHoldsOnlyItsOwnHeaders) {
  for (const auto& entry : fs::directory_iterator(kCore)) {
    if (!entry.is_directory()) continue;
    const std::string layer = entry.path().filename();
    EXPECT_GE(rankOf(layer), 0) << "core/" << layer << " is not in the layer list (core/CMakeLists.txt)";
    const fs::path headers = entry.path() / "include" / "auvlab";
    if (!fs::exists(headers)) continue;
    for (const auto& folder : fs::directory_iterator(headers))
      EXPECT_EQ(folder.path().filename(), layer)
          << folder.path() << ": the headers of core/" << layer << " are auvlab/" << layer << "/*.h";
  }
}

TEST(Layers, NoIncludeOfCorePointsToAHigherLayer) {
  const auto includes = coreIncludes();
  ASSERT_GT(includes.size(), 100u) << "the scan found too few includes to be reading core/";
  int up = 0;
  for (const auto& i : includes) {
    ASSERT_GE(rankOf(i.to), 0) << i.where << " includes auvlab/" << i.to << "/, which is no layer";
    if (rankOf(i.to) > rankOf(i.from)) {
      ++up;
      ADD_FAILURE() << i.where << ": layer " << i.from << " includes the higher layer " << i.to;
    }
  }
  EXPECT_EQ(up, 0);
}

TEST(Layers, TheFoldersIncludeGraphHasNoCycle) {
  std::map<std::string, std::set<std::string>> edges;
  for (const auto& i : coreIncludes())
    if (i.from != i.to) edges[i.from].insert(i.to);
  ASSERT_GE(edges.size(), layers().size() - 1) << "every layer but the lowest includes another";
  std::map<std::string, int> state;
  for (const auto& [folder, targets] : edges) {
    std::vector<std::string> path;
    if (state[folder] == 0 && cycleFrom(folder, edges, state, path)) {
      std::string shown;
      for (const auto& p : path) shown += (shown.empty() ? "" : " -> ") + p;
      ADD_FAILURE() << "the folders include each other: " << shown;
    }
  }
}

TEST(Layers, EachCoreSourceIsCompiledWithTheIncludeRootsOfItsOwnAndLowerLayersOnly) {
  // The build's compile commands (CMAKE_EXPORT_COMPILE_COMMANDS): what makes an include that points up
  // fail to compile.
  std::ifstream in(binaryPath("compile_commands.json"));
  ASSERT_TRUE(in) << "no compile_commands.json in the build folder";
  const auto commands = nlohmann::json::parse(in);
  static const std::regex root(R"re(-I\s*(\S*/core/([A-Za-z0-9_]+)/include)(\s|$))re");
  int checked = 0;
  for (const auto& c : commands) {
    const fs::path file = c.at("file").get<std::string>();
    const std::string relative = fs::relative(file, kCore).string();
    if (relative.rfind("..", 0) == 0) continue;  // not a core source
    const std::string layer = fs::path(relative).begin()->string();
    const std::string command = c.at("command").get<std::string>();
    bool own = false;
    for (std::sregex_iterator m(command.begin(), command.end(), root), end; m != end; ++m) {
      const std::string seen = (*m)[2];
      own = own || seen == layer;
      EXPECT_LE(rankOf(seen), rankOf(layer))
          << relative << " (layer " << layer << ") is compiled with the higher layer's root " << (*m)[1];
    }
    EXPECT_TRUE(own) << relative << " is compiled without its own layer's headers";
    ++checked;
  }
  EXPECT_GT(checked, 40) << "too few core sources in compile_commands.json";
}
