// Scene files: validation errors name FILE:LINE:COL, includes and overrides layer as documented, and
// the resolved configuration reads back to the same scene. Declared parameters, and the one describe()
// dialect that lists both scene keys and plugin parameters (config/describe.h).
#include <gtest/gtest.h>
#include <unistd.h>

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "auvlab/config/params.h"
#include "auvlab/config/schema.h"
#include "auvlab/plugin_api/typed_params.h"
#include "auvlab/scene/scene_loader.h"
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;

namespace {
const char* kMinimal = R"(workspace:
  min: [-50, -50, -40]
  max: [50, 50, 0]
targets:
  spawn_min: [-40, -40, -30]
  spawn_max: [40, 40, -10]
auv:
  start: {position: [0, 0, -20]}
)";

ConfigError loadError(const std::string& file, const std::vector<std::string>& overrides = {}) {
  try {
    loadScene(file, overrides);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ConfigError for " << file;
  return ConfigError("none");
}

// One struct listed once, in the dialect both scene keys and plugin parameters are listed in.
enum class Mode { Soft, Hard };
const EnumNames<Mode>& modeNames() {
  static const EnumNames<Mode> names = {{"soft", Mode::Soft}, {"hard", Mode::Hard}};
  return names;
}
struct Knobs {
  double gain = 0.5;
  int steps = 3;
  bool hold = true;
  std::string label = "a";
  Mode mode = Mode::Soft;
};
template <class V>
void describe(V& v, Knobs& k) {
  v.field("gain", k.gain, {.min = 0, .max = 1, .doc = "a gain"});
  v.field("steps", k.steps, {.min = 1, .max = 9, .doc = "steps"});
  v.field("hold", k.hold, {.doc = "hold"});
  v.field("label", k.label, {.doc = "a label", .choices = {"a", "b"}});
  enumField(v, "mode", k.mode, modeNames(), {.doc = "how"});
  v.check(k.steps > 1 || k.mode == Mode::Soft, "steps", "must exceed 1 when mode is hard");
}
}  // namespace

TEST(SceneConfig, ShippedScenesLoad) {
  for (const char* name : {"default", "tracking_9d", "tracking_18d", "tracking_27d", "tracking_36d",
                           "tracking_dense", "small_open"}) {
    const SceneConfig s = loadScene(sourcePath(std::string("scenes/") + name + ".yaml"));
    EXPECT_EQ(s.name, name);
    EXPECT_FALSE(s.seabed.mesh.empty());
  }
  EXPECT_GE(loadScene(sourcePath("scenes/tracking_dense.yaml")).obstacles.size(), 40u);
  // The feature-dimension axis keeps one world: the four preset scenes differ only in the preset.
  const SceneConfig f9 = loadScene(sourcePath("scenes/tracking_9d.yaml"));
  for (const char* name : {"tracking_18d", "tracking_27d", "tracking_36d"}) {
    const SceneConfig s = loadScene(sourcePath(std::string("scenes/") + name + ".yaml"));
    EXPECT_EQ(s.obstacles.size(), f9.obstacles.size()) << name;
    EXPECT_EQ(s.seabed.mesh, f9.seabed.mesh) << name;
    for (std::size_t i = 0; i < s.obstacles.size() && i < f9.obstacles.size(); ++i)
      EXPECT_EQ(s.obstacles[i].name, f9.obstacles[i].name) << name;
  }
}

TEST(SceneConfig, UnknownKeyNamesFileLineColumn) {
  const auto dir = tempDir("unknown");
  const std::string f = writeFile(dir / "s.yaml", std::string(kMinimal) + "auv_typo:\n  mass_kg: 3\n");
  const ConfigError e = loadError(f);
  EXPECT_EQ(e.where().file, f);
  EXPECT_EQ(e.where().line, 9);
  EXPECT_EQ(e.where().column, 1);
  EXPECT_NE(std::string(e.what()).find("unknown key 'auv_typo'"), std::string::npos) << e.what();
}

TEST(SceneConfig, NestedUnknownKeyAndWrongType) {
  const auto dir = tempDir("nested");
  const std::string a =
      writeFile(dir / "a.yaml", std::string(kMinimal) + "noise:\n  vehicle:\n    sigma_0: 1\n");
  ConfigError e = loadError(a);
  EXPECT_EQ(e.where().line, 11);
  EXPECT_EQ(e.where().column, 5);
  EXPECT_NE(std::string(e.what()).find("noise.vehicle.sigma_0"), std::string::npos);

  const std::string b = writeFile(dir / "b.yaml", std::string(kMinimal) + "episode:\n  max_steps: lots\n");
  e = loadError(b);
  EXPECT_EQ(e.where().line, 10);
  EXPECT_EQ(e.where().column, 14);
  EXPECT_NE(std::string(e.what()).find("must be a number"), std::string::npos);
}

TEST(SceneConfig, OutOfRangeAndBadChoice) {
  const auto dir = tempDir("range");
  const std::string a =
      writeFile(dir / "a.yaml", std::string(kMinimal) + "episode: {dt_s: 0.5}\nepisode: {dt_s: 1}\n");
  ConfigError dup = loadError(a);
  EXPECT_EQ(dup.where().line, 10);
  EXPECT_NE(std::string(dup.what()).find("appears twice"), std::string::npos) << dup.what();
  const std::string b =
      writeFile(dir / "b.yaml", std::string(kMinimal) + "noise:\n  biological: {alpha: 2.5}\n");
  ConfigError e = loadError(b);
  EXPECT_NE(std::string(e.what()).find("out of range (1, 2]"), std::string::npos) << e.what();
  EXPECT_EQ(e.where().line, 10);
  const std::string c = writeFile(dir / "c.yaml", std::string(kMinimal) + "observation: {preset: 20}\n");
  EXPECT_NE(std::string(loadError(c).what()).find("must be 9, 18, 27 or 36"), std::string::npos);
  const std::string d = writeFile(dir / "d.yaml", std::string(kMinimal) + "current: {enabled: true}\n");
  EXPECT_NO_THROW(loadScene(d));
  const ConfigError choice = loadError(d, {"targets.motion.type=teleport"});
  EXPECT_NE(std::string(choice.what()).find("is not one of"), std::string::npos) << choice.what();
}

TEST(SceneConfig, MissingMeshIsAnErrorAtItsLine) {
  const auto dir = tempDir("mesh");
  const std::string f = writeFile(dir / "s.yaml", std::string(kMinimal) + "seabed:\n  mesh: nowhere.obj\n");
  const ConfigError e = loadError(f);
  EXPECT_EQ(e.where().line, 10);
  EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
}

TEST(SceneConfig, AnEmptyMeshPathIsNoSeabedAsTheResolvedSceneWritesIt) {
  // A scene without a seabed resolves to `seabed: {mesh: ""}`; read back (as `auvlab view` reads a run's
  // config.yaml) that is still open water, not the folder of the file.
  const auto dir = tempDir("no-seabed");
  const SceneConfig open = loadScene(writeFile(dir / "s.yaml", kMinimal));
  ASSERT_TRUE(open.seabed.mesh.empty());
  const SceneConfig again = loadScene(writeFile(dir / "resolved.yaml", resolvedSceneYaml(open)));
  EXPECT_TRUE(again.seabed.mesh.empty()) << again.seabed.mesh;
  EXPECT_EQ(resolvedSceneYaml(again), resolvedSceneYaml(open));
}

TEST(SceneConfig, ARequiredKeyOfAMissingSectionIsAnErrorNamingTheFile) {
  const auto dir = tempDir("no-workspace");
  const std::string text = kMinimal;
  const std::string f = writeFile(dir / "s.yaml", text.substr(text.find("targets:")));
  const ConfigError e = loadError(f);
  EXPECT_EQ(e.where().file, f) << e.what();
  EXPECT_NE(std::string(e.what()).find("missing required key 'workspace.min'"), std::string::npos)
      << e.what();
  // With an override on top the file is still the one named, not the override.
  EXPECT_EQ(loadError(f, {"episode.max_steps=5"}).where().file, f);
}

TEST(SceneConfig, StartOutsideWorkspaceIsRejected) {
  const auto dir = tempDir("start");
  const std::string f = writeFile(dir / "s.yaml", std::string(kMinimal));
  EXPECT_NE(std::string(loadError(f, {"auv.start.position=[0, 0, 10]"}).what()).find("outside the workspace"),
            std::string::npos);
}

TEST(SceneConfig, IncludesAndOverridesLayer) {
  const auto dir = tempDir("include");
  writeFile(dir / "base.yaml", std::string(kMinimal) + "episode: {max_steps: 99, dt_s: 0.25}\n");
  const std::string top = writeFile(dir / "top.yaml", "include: base.yaml\nepisode: {max_steps: 40}\n");
  SceneConfig s = loadScene(top);
  EXPECT_EQ(s.episode.max_steps, 40);      // the including file wins
  EXPECT_DOUBLE_EQ(s.episode.dt_s, 0.25);  // mappings merge key by key
  EXPECT_DOUBLE_EQ(s.auv.start.position.z(), -20);
  s = loadScene(top, {"auv.mass_kg=33", "episode.max_steps=12"});  // --set beats every file
  EXPECT_DOUBLE_EQ(s.auv.mass_kg, 33);
  EXPECT_EQ(s.episode.max_steps, 12);
  const ConfigError e = loadError(top, {"auv.mass=3"});
  EXPECT_EQ(e.where().file, "--set auv.mass=3");
  EXPECT_NE(std::string(e.what()).find("unknown key 'auv.mass'"), std::string::npos);
}

// SceneFile parses the file once and reads it under each set of overrides as loadScene does; a load,
// refused or not, leaves the shared layers as they were (the next load sees the file alone).
TEST(SceneConfig, ASceneFileLoadsAsLoadSceneDoesUnderEveryOverrideSet) {
  const std::string file = sourcePath("scenes/tracking_9d.yaml");
  const SceneFile scene(file);
  const std::vector<std::vector<std::string>> sets = {
      {},
      {"auv.mass_kg=41", "episode.max_steps=123"},
      {"obstacles=[]"},
      {"auv.mass=3"},                    // unknown key: refused
      {"current.mean_flow_mps=[1, 2]"},  // wrong length: refused
      {"episode: {max_steps: 7}"},
      {},
  };
  for (const auto& set : sets) {
    std::optional<std::string> expected, got;
    try {
      expected = resolvedSceneYaml(loadScene(file, set));
    } catch (const ConfigError& e) {
      expected = std::string("error: ") + e.what();
    }
    try {
      got = resolvedSceneYaml(scene.load(set));
    } catch (const ConfigError& e) {
      got = std::string("error: ") + e.what();
    }
    EXPECT_EQ(*got, *expected) << "overrides: " << ::testing::PrintToString(set);
  }
  EXPECT_EQ(scene.load({"episode.max_steps=7"}).episode.max_steps, 7);
  EXPECT_EQ(scene.load().episode.max_steps, loadScene(file).episode.max_steps);
}

TEST(SceneConfig, IncludeCycleIsReported) {
  const auto dir = tempDir("cycle");
  writeFile(dir / "a.yaml", "include: b.yaml\n");
  const std::string b = writeFile(dir / "b.yaml", "include: a.yaml\n");
  const ConfigError e = loadError(b);
  EXPECT_NE(std::string(e.what()).find("include cycle"), std::string::npos);
  // The error points at the include entry that closes the cycle: a.yaml's, naming b.yaml.
  EXPECT_EQ(std::filesystem::path(e.where().file).filename(), "a.yaml");
  EXPECT_EQ(e.where().line, 1);
  EXPECT_NE(std::string(e.what()).find("b.yaml"), std::string::npos);
}

TEST(SceneConfig, ResolvedYamlReadsBackIdentically) {
  const SceneConfig s = loadScene(sourcePath("scenes/default.yaml"));
  const std::string text = resolvedSceneYaml(s);
  const auto dir = tempDir("resolved");
  const std::string f = writeFile(dir / "resolved.yaml", text);
  const SceneConfig again = loadScene(f);
  EXPECT_EQ(resolvedSceneYaml(again), text);
  EXPECT_EQ(again.obstacles.size(), s.obstacles.size());
}

TEST(Params, ASetReadsTheNumbersItConvertedWhenMadeAndKeepsTheValuesAsWritten) {
  const std::vector<ParamDecl> decls = {
      ParamDecl::real("lr", 1e-3, 0.0, 1.0, "rate"), ParamDecl::integer("batch", 64, 1, 4096, "batch"),
      ParamDecl::flag("dueling", false, "dueling"), ParamDecl::text("mode", "a", {"a", "b"}, "mode")};
  const ParamSet p(decls, {{"lr", "0.25", {}}, {"batch", "32.0", {}}, {"dueling", "yes", {}}}, "test");
  EXPECT_EQ(p.real("lr"), 0.25);
  EXPECT_EQ(p.integer("batch"), 32);
  EXPECT_EQ(p.real("batch"), 32.0);
  EXPECT_TRUE(p.flag("dueling"));
  EXPECT_EQ(p.text("mode"), "a");
  EXPECT_EQ(p.values().at("lr"), "0.25");     // as written
  EXPECT_EQ(p.values().at("batch"), "32.0");  // as written, read as the integer 32
  EXPECT_EQ(p.values().at("dueling"), "true");
  const ParamSet defaults(decls, {}, "test");
  EXPECT_EQ(defaults.real("lr"), 1e-3);
  EXPECT_EQ(defaults.integer("batch"), 64);
  EXPECT_THROW((void)defaults.real("undeclared"), std::logic_error);
}

TEST(Params, ADefaultThatIsNoNumberFailsWhereItIsReadNotWhereTheSetIsMade) {
  ParamDecl broken = ParamDecl::real("gain", 1.0, 0.0, 2.0, "gain");
  broken.default_value = "fast";  // a plugin's bug: the set is still made, reading it throws
  const ParamSet p({broken}, {}, "test");
  EXPECT_THROW((void)p.real("gain"), std::invalid_argument);
}

TEST(Describe, OneDescriptionReadsASceneMappingAndDeclaresAndReadsPluginParameters) {
  const auto dir = tempDir("describe-dialect");
  const std::string file = writeFile(dir / "knobs.yaml", "gain: 0.25\nsteps: 4\nhold: false\nmode: hard\n");
  const Knobs from_yaml = readConfig<Knobs>(ConfigNode::loadFile(file));

  const std::vector<ParamDecl> decls = declareParams(Knobs{});
  ASSERT_EQ(decls.size(), 5u);
  EXPECT_EQ(decls[0].type, ParamDecl::Type::Real);
  EXPECT_EQ(decls[0].default_value, "0.5");
  EXPECT_EQ(decls[0].max, 1.0);
  EXPECT_EQ(decls[1].type, ParamDecl::Type::Int);
  EXPECT_EQ(decls[1].min, 1.0);
  EXPECT_EQ(decls[2].type, ParamDecl::Type::Bool);
  EXPECT_EQ(decls[3].choices, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(decls[4].type, ParamDecl::Type::String);  // an enum: its spelling, restricted to the table's
  EXPECT_EQ(decls[4].choices, (std::vector<std::string>{"soft", "hard"}));
  EXPECT_EQ(decls[4].default_value, "soft");
  const Knobs from_params = readParams<Knobs>(
      ParamSet(decls, {{"gain", "0.25", {}}, {"steps", "4", {}}, {"hold", "false", {}}, {"mode", "hard", {}}},
               "test"));

  for (const Knobs& k : {from_yaml, from_params}) {
    EXPECT_EQ(k.gain, 0.25);
    EXPECT_EQ(k.steps, 4);
    EXPECT_FALSE(k.hold);
    EXPECT_EQ(k.label, "a");
    EXPECT_EQ(k.mode, Mode::Hard);
  }
  // A spelling the table lacks is refused naming the choices, in a file and as a parameter alike.
  const std::string bad = writeFile(dir / "bad.yaml", "mode: medium\n");
  EXPECT_NE(configErrorOf([&] { readConfig<Knobs>(ConfigNode::loadFile(bad)); }).find("soft"),
            std::string::npos);
  EXPECT_NE(configErrorOf([&] {
              ParamSet(decls, {{"mode", "medium", {"p.yaml", 2, 3}}}, "test");
            }).find("p.yaml:2:3: parameter 'mode' of test: 'medium' is not one of: soft, hard"),
            std::string::npos);
}

TEST(Describe, AParameterCheckAcrossFieldsNamesTheParameter) {
  const std::vector<ParamDecl> decls = declareParams(Knobs{});
  const ParamSet set(decls, {{"steps", "1", {}}, {"mode", "hard", {}}}, "test");
  EXPECT_EQ(configErrorOf([&] { readParams<Knobs>(set); }),
            "parameter 'steps': must exceed 1 when mode is hard");
}

namespace {
/// One number described with the Spec a test gives.
struct OneNumber {
  long n = 7;
  Spec spec;
};
template <class V>
void describe(V& v, OneNumber& o) {
  v.field("n", o.n, o.spec);
}
}  // namespace

TEST(Describe, AUnitFollowsAParametersDocAndSceneOnlyEntriesAreRefusedNamingIt) {
  OneNumber with_unit;
  with_unit.spec = {.min = 0, .max = 50, .unit = "m", .doc = "a distance"};
  EXPECT_EQ(declareParams(with_unit).front().doc, "a distance (m)");
  for (const Spec& scene_only : {Spec{.required = true}, Spec{.path = true}, Spec{.exclusive_min = true}}) {
    OneNumber o;
    o.spec = scene_only;
    try {
      declareParams(o);
      ADD_FAILURE() << "a scene-only Spec entry was accepted for a parameter";
    } catch (const std::logic_error& e) {
      EXPECT_NE(std::string(e.what()).find("parameter 'n'"), std::string::npos) << e.what();
    }
  }
}

TEST(Describe, AnIntegerParameterWithoutBoundsTakesItsTypesLimits) {
  const std::vector<ParamDecl> decls = declareParams(OneNumber{});
  ASSERT_EQ(decls.size(), 1u);
  EXPECT_EQ(decls[0].type, ParamDecl::Type::Int);
  EXPECT_EQ(decls[0].default_value, "7");
  EXPECT_EQ(decls[0].min, static_cast<double>(std::numeric_limits<long>::min()));
  EXPECT_EQ(decls[0].max, static_cast<double>(std::numeric_limits<long>::max()));
  EXPECT_EQ(readParams<OneNumber>(ParamSet(decls, {{"n", "123456789012", {}}}, "test")).n, 123456789012L);
}
