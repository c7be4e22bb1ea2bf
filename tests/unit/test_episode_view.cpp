// `auvlab view`'s data (issue 17): the shapes drawn are the collision shapes, the motion is the episode's.
// The page itself is tested in headless Chromium (tests/integration/scripts/test_view.sh).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "auvlab/app/episode_view.h"
#include "auvlab/common/error.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/scene/scene_loader.h"
#include "auvlab/world/display_mesh.h"
#include "test_support.h"

namespace auvlab {
namespace {
namespace fs = std::filesystem;

// Volume enclosed by a triangle mesh (divergence theorem): positive only if every triangle faces out.
double enclosedVolume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6;
  return v;
}

TEST(EpisodeView, PrimitivesAreTessellatedFacingOutWithTheirVolume) {
  const double pi = 3.14159265358979;
  const struct {
    CollisionShape shape;
    double volume, tolerance;
  } cases[] = {
      {CollisionShape::box({2, 3, 4}), 24.0, 1e-12},
      {CollisionShape::cylinder(1.5, 4), pi * 1.5 * 1.5 * 4, 0.02},
      {CollisionShape::sphere(2), 4.0 / 3 * pi * 8, 0.04},
      {CollisionShape::capsule(1, 3), pi * 3 + 4.0 / 3 * pi, 0.04},
  };
  for (const auto& c : cases) {
    const TriangleMesh m = displayMesh(c.shape);
    EXPECT_EQ(meshProblem(m), "");
    const double v = enclosedVolume(m);
    EXPECT_GT(v, 0) << "inward-facing triangles";
    EXPECT_NEAR(v / c.volume, 1.0, c.tolerance) << static_cast<int>(c.shape.type);
  }
}

// Every text a run can name (a scene, an agent) is in the page's JSON; none may end or hide its script.
TEST(EpisodeViewPage, TheEmbeddedJsonHoldsNothingThatEndsOrHidesAScriptAndParsesToTheSameValue) {
  const std::vector<std::string> hostile = {"</script><script>alert(1)</script>",
                                            "<!--<script>",
                                            "a & b > c",
                                            "line\u2028and\u2029paragraph",
                                            "\\<\\/",
                                            "\\u003c",
                                            "]]> -->"};
  const nlohmann::json data = {
      {"scene", hostile[0]}, {"<names>", hostile}, {"nested", {{"a&b", {{"</x>", 1}}}}}};
  const std::string safe = scriptSafeJson(data.dump());
  for (const char* bad : {"<", ">", "&", "\u2028", "\u2029"})
    EXPECT_EQ(safe.find(bad), std::string::npos) << bad << " in " << safe;
  EXPECT_EQ(nlohmann::json::parse(safe), data);

  // In the page: the data element ends at its own closing tag, and what it holds is the data.
  const std::string page = episodeViewHtml(data.dump());
  const std::string open = "<script type=\"application/json\" id=\"episode-data\">";
  const auto begin = page.find(open);
  ASSERT_NE(begin, std::string::npos);
  const auto end = page.find("</script>", begin);
  EXPECT_EQ(nlohmann::json::parse(page.substr(begin + open.size(), end - begin - open.size())), data);
}

class EpisodeViewOfARun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::tempDir("episode-view");
    RunOptions o;
    o.scene_file = test::sourcePath("scenes/tracking_dense.yaml");  // has drifting and patrolling obstacles
    o.agent = "greedy";
    o.episodes = 2;
    o.seed = 3;
    o.out_dir = (dir_ / "run").string();
    o.progress = false;
    PluginRegistry registry;
    runJob(o, registry);
  }
  static fs::path dir_;
};
fs::path EpisodeViewOfARun::dir_;

TEST_F(EpisodeViewOfARun, FramesObstaclesAndEventsAreTheEpisodes) {
  const std::string run = (dir_ / "run").string();
  const auto view = nlohmann::json::parse(episodeViewJson(run, 1));
  const std::string traj = test::readFile(run + "/trajectories/episode_00001.csv");
  const auto rows = static_cast<std::size_t>(std::count(traj.begin(), traj.end(), '\n') - 1);
  ASSERT_EQ(view["frames"]["time_s"].size(), rows);
  ASSERT_EQ(view["frames"]["vehicle"].size(), rows);

  const SceneConfig scene = loadScene(test::sourcePath("scenes/tracking_dense.yaml"));
  const auto assets = SceneAssets::build(scene);
  ASSERT_EQ(view["obstacles"].size(), assets->obstacles().size());
  int moving = 0;
  for (std::size_t i = 0; i < assets->obstacles().size(); ++i) {
    const ObstacleAsset& o = assets->obstacles()[i];
    const auto& poses = view["obstacles"][i]["poses"];
    if (o.motion.type == ObstacleMotionType::Static) {
      ASSERT_EQ(poses.size(), 1u);
      continue;
    }
    ++moving;
    ASSERT_EQ(poses.size(), rows);
    // Where the environment put the obstacle at the last frame's time.
    const double t = view["frames"]["time_s"].back();
    const Vec3 p_W = obstaclePoseAt(o, t, scene.workspace).translation();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(poses.back()[k].get<double>(), p_W[k], 0.006);
    EXPECT_NE(poses.front()[0], poses.back()[0]);
  }
  EXPECT_GT(moving, 0);

  // The last event is how the episode ended (episodes.csv), and each capture is a target's flag rising.
  const auto& events = view["events"];
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back()["type"], view["result"]["termination"]);
  int captures = 0;
  for (const auto& e : events) captures += e["type"] == "capture";
  EXPECT_EQ(captures, view["result"]["targets_captured"].get<int>());
  EXPECT_FALSE(view["current"]["points"].empty());
  EXPECT_GT(view["seabed"]["triangles"].size(), 1000u);
}

TEST_F(EpisodeViewOfARun, AnEpisodeTheRunDoesNotHoldOrACutTrajectoryIsBadInput) {
  const std::string run = (dir_ / "run").string();
  try {
    episodeViewJson(run, 2);
    FAIL() << "episode 2 of a 2-episode run was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("episodes.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0..1"), std::string::npos) << e.what();
  }
  const fs::path copy = dir_ / "cut";
  fs::copy(run, copy, fs::copy_options::recursive);
  const fs::path traj = copy / "trajectories" / "episode_00000.csv";
  std::string text = test::readFile(traj.string());
  test::writeFile(traj, text.substr(0, text.size() / 2));  // cut in the middle of a row
  try {
    episodeViewJson(copy.string(), 0);
    FAIL() << "a cut trajectory was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("episode_00000.csv"), std::string::npos) << e.what();
  }
  EXPECT_THROW(episodeViewJson((dir_ / "nothing").string(), 0), ConfigError);
}

}  // namespace
}  // namespace auvlab
