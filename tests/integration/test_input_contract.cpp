// The input contract (issue 15): every bad input a user can hand auvlab is refused before anything
// runs, with exit code 2 and one message naming the file (for YAML the line and column; for a mesh the
// scene line that names it, then the mesh and what is wrong with it). One test per input class.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>

#include "auvlab/common/error.h"
#include "auvlab/run/checkpoint.h"
#include "auvlab/run/run_lock.h"
#include "test_support.h"

using namespace auvlab::test;
namespace fs = std::filesystem;

namespace {
/// A scene on small_open with one mesh rock read from `mesh`; the rock's entry is on line 3.
std::string sceneWithMesh(const fs::path& dir, const std::string& mesh) {
  return writeFile(dir / "scene.yaml", "include: " + sourcePath("scenes/small_open.yaml") +
                                           "\nobstacles:\n  - {name: rock, type: mesh, mesh: " + mesh +
                                           ", pose: {position: [0, 30, -20]}}\n");
}

/// `auvlab validate` of a file holding `text`: exit 2, the message names the file followed by
/// `after_name` (its location) and says `phrase`.
void expectValidateRefuses(const std::string& tag, const std::string& file, const std::string& text,
                           const std::string& after_name, const std::string& phrase) {
  const std::string f = writeFile(tempDir(tag) / file, text);
  const auto [code, output] = runAuvlab("validate " + f);
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find(f + after_name), std::string::npos) << output;
  EXPECT_NE(output.find(phrase), std::string::npos) << output;
}

struct BadMesh {
  const char* name;
  const char* content;  // nullptr: a directory
  const char* problem;  // part of the message
};
}  // namespace

TEST(InputContract, ValidateRefusesEveryBrokenMeshNamingTheSceneLineAndTheMesh) {
  const BadMesh cases[] = {
      {"garbage.obj", "\x01\x02 not a mesh \xff\xfe\n", ""},
      {"empty.obj", "", ""},
      {"folder.obj", nullptr, "is a directory"},
      {"index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", ""},
      {"flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "degenerate"},
      {"huge.obj", "v 0 0 0\nv 1e7 0 0\nv 0 1 0\nf 1 2 3\n", "extends beyond"},
      // A PLY header cut short: assimp 5.2's PLY importer never returns on it (found by fuzz_mesh), so
      // formats other than OBJ and STL are refused before assimp sees them.
      {"cut.ply",
       "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty list uchar int vert 2 3\n",
       "format '.ply' is not read"},
  };
  for (const auto& c : cases) {
    const auto dir = tempDir(std::string("contract-mesh-") + c.name);
    const fs::path mesh = dir / c.name;
    if (c.content)
      writeFile(mesh, c.content);
    else
      fs::create_directories(mesh);
    const std::string scene = sceneWithMesh(dir, mesh.string());
    const auto [code, output] = runAuvlab("validate " + scene);
    EXPECT_EQ(code, 2) << c.name << ": " << output;
    EXPECT_NE(output.find(scene + ":3:"), std::string::npos) << c.name << ": " << output;
    EXPECT_NE(output.find("mesh " + mesh.string() + ": "), std::string::npos) << c.name << ": " << output;
    EXPECT_NE(output.find(c.problem), std::string::npos) << c.name << ": " << output;
    EXPECT_EQ(output.find("internal error"), std::string::npos) << output;
  }
}

TEST(InputContract, ABinaryStlWithANanVertexIsRefused) {
  // Binary STL: 80-byte header, triangle count, then per triangle a normal, 3 vertices, 2 spare bytes.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float triangle[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, nan, 1, 0};
  std::string bytes(80, 'x');
  const std::uint32_t count = 1;
  bytes.append(reinterpret_cast<const char*>(&count), 4);
  bytes.append(reinterpret_cast<const char*>(triangle), sizeof triangle);
  bytes.append(2, '\0');
  const auto dir = tempDir("contract-mesh-nan");
  const fs::path mesh = dir / "nan.stl";
  std::ofstream(mesh, std::ios::binary) << bytes;
  const std::string scene = sceneWithMesh(dir, mesh.string());
  const auto [code, output] = runAuvlab("validate " + scene);
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find(scene + ":3:"), std::string::npos) << output;
  EXPECT_NE(output.find("mesh " + mesh.string() + ": bad mesh: vertex"), std::string::npos) << output;
  EXPECT_NE(output.find("is not finite"), std::string::npos) << output;
}

TEST(InputContract, AGoodMeshStillLoads) {
  const auto dir = tempDir("contract-mesh-good");
  const std::string scene = sceneWithMesh(dir, sourcePath("meshes/rock_a.obj"));
  const auto [code, output] = runAuvlab("validate " + scene);
  EXPECT_EQ(code, 0) << output;
}

TEST(InputContract, AliasBombIsRefusedAtTheAliasThatExceedsTheBudget) {
  // Nine levels of nine aliases: 9^9 (387 million) scalars from 400 bytes.
  std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level <= 9; ++level) {
    const std::string prev = "*a" + std::to_string(level - 1);
    text += "a" + std::to_string(level) + ": &a" + std::to_string(level) + " [";
    for (int k = 0; k < 9; ++k) text += (k ? ", " : "") + prev;
    text += "]\n";
  }
  expectValidateRefuses("contract-bomb", "bomb.yaml", text, ":", "expands to more than");
}

TEST(InputContract, AnAliasInsideTheNodeItNamesIsRefusedNotFollowedForever) {
  // `&a [*a]` makes yaml-cpp's tree a cycle; reading it recursed until the stack overflowed (exit 139).
  expectValidateRefuses("contract-cycle", "cycle.yaml", "a: &a [*a]\n", ":1:", "(a cycle)");
  expectValidateRefuses("contract-cycle-map", "cycle-map.yaml", "name: x\nnotes: &n {b: [1, *n]}\n",
                        ":2:", "(a cycle)");
  const auto [code, output] =
      runAuvlab("validate " + sourcePath("scenes/small_open.yaml") + " --set 'episode.max_steps=&a [*a]'");
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("(a cycle)"), std::string::npos) << output;
}

TEST(InputContract, DeepNestingIsRefused) {
  expectValidateRefuses("contract-deep", "deep.yaml",
                        "a: " + std::string(200, '[') + std::string(200, ']') + "\n", ":1:", "nests deeper");
}

// A mapping as a key (here a tagged one in a flow mapping, as fuzz_experiment produced) is refused at
// its line; it used to escape as yaml-cpp's "bad conversion", an internal error.
TEST(InputContract, AKeyThatIsNotANameIsRefusedAtItsLine) {
  expectValidateRefuses("contract-key", "key.yaml", "name: k\nagent: {name: greedy, !params: {a: 1}}\n",
                        ":2:", "a key must be a plain name");
}

TEST(InputContract, AControlCharacterIsRefusedAtItsPosition) {
  // The fuzz_experiment finding: yaml-cpp emits null nodes without end on some control characters.
  expectValidateRefuses("contract-control", "control.yaml",
                        std::string("name: k\nagent: {n\x03"
                                    "ame: x}\n"),
                        ":2:10:", "control character 0x03");
  expectValidateRefuses("contract-nul", "nul.yaml",
                        std::string(",e\x03\x01jie\x05"
                                    "b u \0\0ob \0\0",
                                    19),
                        ":1:3:", "YAML allows only printable characters");
}

TEST(InputContract, MoreThanOneYamlDocumentIsRefusedWhereTheSecondStarts) {
  // The second fuzz_experiment finding: yaml-cpp reads a lone ',' (here ",#") as empty documents
  // without end, which only the node bound stopped (3 s under ASan); a '---' line starts a real second.
  expectValidateRefuses("contract-comma", "comma.yaml", ",#", ":1:1:", "more than one YAML document");
  expectValidateRefuses("contract-documents", "two.yaml", "name: a\n---\nname: b\n",
                        ":2:1:", "more than one YAML document");
}

TEST(InputContract, APathThatIsNotARegularFileIsRefused) {
  // A device or pipe would be read without end (/dev/zero) or has no folder for its includes.
  for (const char* path : {"/dev/null", "/dev/zero", "/dev/stdin"}) {
    const auto [code, output] = runAuvlab(std::string("validate ") + path + " < /dev/null");
    EXPECT_EQ(code, 2) << path << ": " << output;
    EXPECT_NE(output.find("is not a regular file"), std::string::npos) << output;
  }
}

TEST(InputContract, APathTheSystemRefusesIsExitTwoNotAnInternalError) {
  // The third fuzz_experiment finding: a file name over 255 bytes made std::filesystem throw, which
  // escaped as an internal error. Every input path (scene, include, experiment, checkpoint, --out).
  const auto dir = tempDir("contract-long");
  const std::string long_name = std::string(300, 'c') + ".yaml";
  const std::string scene = writeFile(dir / "inc.yaml", "include: " + long_name + "\n");
  const std::string experiment =
      writeFile(dir / "e.yaml",
                "name: e\nseeds: [1]\nscenes:\n  - {file: " + long_name + "}\nagents:\n  - {name: greedy}\n");
  const std::string shipped = sourcePath("scenes/small_open.yaml");
  for (const std::string& args :
       {"validate " + (dir / long_name).string(), "validate " + scene,
        "experiment " + experiment + " --check --out " + (dir / "x").string(),
        "run " + shipped + " --agent dhea_mecd --episodes 1 --out " + (dir / "r").string() +
            " --checkpoint " + (dir / long_name).string(),
        "run " + shipped + " --agent greedy --episodes 1 --out " + (dir / long_name).string()}) {
    const auto [code, output] = runAuvlab(args);
    EXPECT_EQ(code, 2) << args << ": " << output;
    EXPECT_EQ(output.find("internal error"), std::string::npos) << output;
  }
  const auto [code, output] = runAuvlab("validate " + scene);
  EXPECT_NE(output.find(scene + ":1:10: included file"), std::string::npos) << output;
  EXPECT_NE(output.find("File name too long"), std::string::npos) << output;
}

TEST(InputContract, EmptySceneFileIsNamed) {
  expectValidateRefuses("contract-empty", "empty.yaml", "# nothing but a comment\n", ": the file is empty",
                        "the file is empty");
}

TEST(InputContract, UnknownAgentListsPlannersToo) {
  const auto dir = tempDir("contract-agent");
  const auto [code, output] = runAuvlab("run " + sourcePath("scenes/small_open.yaml") +
                                        " --agent nobody --episodes 1 --quiet --out " + (dir / "r").string());
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("unknown agent 'nobody'"), std::string::npos) << output;
  EXPECT_NE(output.find("greedy"), std::string::npos) << output;
  EXPECT_NE(output.find("planners (agents too): "), std::string::npos) << output;
  EXPECT_NE(output.find("rrtconnect"), std::string::npos) << output;
}

TEST(InputContract, ASecondProcessOnARunDirectoryIsRefusedAndAStaleLockFileIsNot) {
  const auto dir = tempDir("contract-lock");
  const fs::path out = dir / "r";
  const std::string args = "run " + sourcePath("scenes/small_open.yaml") +
                           " --agent greedy --episodes 1 --quiet --out " + out.string();
  {
    const auvlab::RunDirectoryLock held(out);  // this test process is the "other" auvlab
    const auto [code, output] = runAuvlab(args);
    EXPECT_EQ(code, 2) << output;
    EXPECT_NE(output.find(out.string() + ": the run directory is in use by another auvlab process (pid " +
                          std::to_string(::getpid()) + ")"),
              std::string::npos)
        << output;
    EXPECT_FALSE(fs::exists(out / "episodes.csv")) << "nothing written by the refused process";
  }
  // The holder is gone (the kernel dropped its flock); the .lock file it left blocks nothing.
  ASSERT_TRUE(fs::exists(out / ".lock"));
  const auto [code, output] = runAuvlab(args);
  EXPECT_EQ(code, 0) << output;
  EXPECT_TRUE(fs::exists(out / "episodes.csv"));
}

namespace auvlab {
// Manifests whose keys have the wrong type, or that name a file outside the checkpoint, are bad input
// naming manifest.json, not an internal error (the inputs are tests/fuzz/regressions/checkpoint/).
TEST(InputContract, AMalformedCheckpointManifestIsRefusedNamingIt) {
  const auto dir = test::tempDir("contract-manifest") / "ckpt-000004";
  fs::create_directories(dir / "learner");
  std::ofstream(dir / "learner" / "state.pt") << "learner bytes";
  for (const auto& input : fs::directory_iterator(test::sourcePath("tests/fuzz/regressions/checkpoint"))) {
    fs::copy_file(input.path(), dir / "manifest.json", fs::copy_options::overwrite_existing);
    try {
      verifyCheckpoint(resolveCheckpoint(dir.string()));
      ADD_FAILURE() << input.path() << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("manifest.json"), std::string::npos) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << input.path() << ": not a ConfigError: " << e.what();
    }
  }
}
}  // namespace auvlab
