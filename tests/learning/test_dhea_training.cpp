// Training through the command line: checkpoints, exact resume, greedy evaluation of a checkpoint, and
// the per-episode learner statistics. Small and fast (a few seconds on 2 cores), seeded.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "test_support.h"

using namespace auvlab::test;

namespace {
int run(const std::string& args) {
  const std::string cmd = binaryPath("bin/auvlab") + " " + args + " > /dev/null 2>&1";
  return WEXITSTATUS(std::system(cmd.c_str()));
}
const std::string kSmall =
    " --set agent.params.warmup_steps=100 --set agent.params.batch_size=16"
    " --set agent.params.buffer_size=5000 --set episode.max_steps=60 --quiet";
}  // namespace

TEST(DheaMecdTraining, ResumeEqualsAnUninterruptedRunBitForBit) {
  const auto dir = tempDir("dhea-resume");
  const std::string scene = sourcePath("scenes/small_open.yaml");
  const std::string whole = (dir / "whole").string(), split = (dir / "split").string();
  ASSERT_EQ(run("train " + scene + " --agent dhea_mecd --episodes 4 --seed 3 --checkpoint-every 2 --out " +
                whole + kSmall),
            0);
  ASSERT_EQ(run("train " + scene + " --agent dhea_mecd --episodes 2 --seed 3 --checkpoint-every 2 --out " +
                split + kSmall),
            0);
  ASSERT_EQ(
      run("train " + scene + " --agent dhea_mecd --episodes 4 --seed 3 --checkpoint-every 2 --resume --out " +
          split + kSmall),
      0);
  const std::string a = readFile(whole + "/episodes.csv"), b = readFile(split + "/episodes.csv");
  EXPECT_EQ(a, b);
  // 4 rows plus the header, with the learner's statistics as columns.
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 5);
  for (const char* column :
       {"epsilon", "q_loss", "actor_loss", "mean_q", "gate_entropy", "expert_0", "expert_4"})
    EXPECT_NE(a.find(column), std::string::npos) << column;
  // The run record names the kernels that decided the rounding (docs/dependencies.md).
  const std::string config = readFile(whole + "/config.yaml");
  EXPECT_NE(config.find("openblas_kernels"), std::string::npos);
  EXPECT_NE(config.find("dnnl_kernels"), std::string::npos);
  EXPECT_EQ(config.find("not loaded"), std::string::npos)
      << "the learner's libraries are loaded when recorded";
  // The checkpoint folder: the latest pointer, a manifest, every piece of learner state.
  EXPECT_EQ(readFile(whole + "/checkpoints/latest"), "ckpt-000004");
  for (const char* f :
       {"manifest.json", "learner/networks.pt", "learner/critic_adam.pt", "learner/actor_adam.pt",
        "learner/replay.bin", "learner/torch_rng.pt", "learner/learner.json"})
    EXPECT_TRUE(std::filesystem::exists(whole + "/checkpoints/ckpt-000004/" + f)) << f;
  // Resuming with another seed is refused and leaves the results alone.
  EXPECT_EQ(
      run("train " + scene + " --agent dhea_mecd --episodes 6 --seed 4 --resume --out " + split + kSmall), 2);
  EXPECT_EQ(readFile(split + "/episodes.csv"), b);
}

TEST(DheaMecdTraining, ResumingAFinishedTrainingLeavesItsRunDirectoryAsItIs) {
  // A resume with nothing left to train used to rewrite summary.json with the rates of a process that
  // trained nothing (0 steps/s, a wall time of microseconds) and config.yaml with its own revision.
  const auto dir = tempDir("dhea-train-finished");
  const std::string train = "train " + sourcePath("scenes/small_open.yaml") +
                            " --agent dhea_mecd --seed 1 --checkpoint-every 1 --out " + (dir / "t").string() +
                            kSmall;
  ASSERT_EQ(run(train + " --episodes 2"), 0);
  const std::string summary = readFile((dir / "t" / "summary.json").string());
  const std::string config = readFile((dir / "t" / "config.yaml").string());
  ASSERT_NE(summary.find("\"env_steps_per_second\""), std::string::npos) << summary;
  ASSERT_EQ(summary.find("\"env_steps_per_second\": 0.0,"), std::string::npos) << summary;
  ASSERT_EQ(run(train + " --episodes 2 --resume"), 0);
  EXPECT_EQ(readFile((dir / "t" / "summary.json").string()), summary);
  EXPECT_EQ(readFile((dir / "t" / "config.yaml").string()), config);
  ASSERT_EQ(run(train + " --episodes 3 --resume"), 0);  // a larger budget still continues
  EXPECT_NE(readFile((dir / "t" / "summary.json").string()).find("\"episodes\": 3"), std::string::npos);
}

TEST(DheaMecdTraining, PaperVariantWithStoredStateResumesBitForBit) {
  // The recurrent state rides in replay (R2D2's stored state) and the epsilon counts episodes: both
  // must survive a checkpoint so that a resumed run equals an uninterrupted one.
  const auto dir = tempDir("dhea-paper-resume");
  const std::string scene = sourcePath("scenes/small_open.yaml");
  const std::string whole = (dir / "whole").string(), split = (dir / "split").string();
  const std::string train = "train " + scene + " --agent dhea_mecd_paper --seed 3 --checkpoint-every 2 ";
  ASSERT_EQ(run(train + "--episodes 4 --out " + whole + kSmall), 0);
  ASSERT_EQ(run(train + "--episodes 2 --out " + split + kSmall), 0);
  ASSERT_EQ(run(train + "--episodes 4 --resume --out " + split + kSmall), 0);
  const std::string a = readFile(whole + "/episodes.csv"), b = readFile(split + "/episodes.csv");
  EXPECT_EQ(a, b);
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 5);
  // The checkpoint records the resolved parameters: the paper's defaults.
  const std::string learner = readFile(whole + "/checkpoints/ckpt-000004/learner/learner.json");
  EXPECT_NE(learner.find("\"recurrent_state\": \"stored\""), std::string::npos) << learner;
  EXPECT_NE(learner.find("\"episodes\": 4"), std::string::npos);
}

TEST(DheaMecdTraining, OldCheckpointsArePrunedToTheKeepCount) {
  const auto dir = tempDir("dhea-prune");
  const std::string out = (dir / "run").string();
  ASSERT_EQ(run("train " + sourcePath("scenes/small_open.yaml") +
                " --agent dhea_mecd --episodes 4 --seed 2 --checkpoint-every 1 --keep-checkpoints 2 --out " +
                out + kSmall),
            0);
  std::vector<std::string> kept;
  for (const auto& e : std::filesystem::directory_iterator(out + "/checkpoints"))
    if (e.is_directory()) kept.push_back(e.path().filename().string());
  std::sort(kept.begin(), kept.end());
  EXPECT_EQ(kept, (std::vector<std::string>{"ckpt-000003", "ckpt-000004"}));
  EXPECT_EQ(readFile(out + "/checkpoints/latest"), "ckpt-000004");
  EXPECT_EQ(
      run("train " + sourcePath("scenes/small_open.yaml") +
          " --agent dhea_mecd --episodes 4 --keep-checkpoints 0 --out " + (dir / "bad").string() + kSmall),
      2)
      << "a keep count below 1 is refused";
}

TEST(DheaMecdTraining, DamagedOrForeignCheckpointsAreRefusedNamingTheFile) {
  // manifest.json lists every file's size and checksum; --checkpoint and --resume verify them before
  // the learner loads anything, and a refusal is exit 2 naming the bad file.
  const auto dir = tempDir("dhea-damaged");
  const std::string scene = sourcePath("scenes/small_open.yaml"), out = (dir / "run").string();
  ASSERT_EQ(run("train " + scene + " --agent dhea_mecd --episodes 2 --seed 6 --checkpoint-every 2 --out " +
                out + kSmall),
            0);
  const std::string ckpt = out + "/checkpoints/ckpt-000002";
  const std::string manifest = readFile(ckpt + "/manifest.json");
  EXPECT_NE(manifest.find("\"learner/networks.pt\""), std::string::npos);
  EXPECT_NE(manifest.find("\"version\": 2"), std::string::npos);
  const std::string eval =
      "run " + scene + " --agent dhea_mecd --episodes 1 --out " + (dir / "eval").string();
  const auto output = [&](const std::string& args) {
    const std::string log = (dir / "log.txt").string();
    const int code =
        WEXITSTATUS(std::system((binaryPath("bin/auvlab") + " " + args + " > " + log + " 2>&1").c_str()));
    return std::make_pair(code, readFile(log));
  };
  // A byte changed in the replay: refused, naming replay.bin.
  const std::string replay = ckpt + "/learner/replay.bin";
  {
    std::fstream f(replay, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x5a');
  }
  auto [code, text] = output(eval + " --checkpoint " + out + "/checkpoints");
  EXPECT_EQ(code, 2);
  EXPECT_NE(text.find("replay.bin"), std::string::npos) << text;
  EXPECT_NE(text.find("checksum"), std::string::npos) << text;
  EXPECT_EQ(text.find("internal error"), std::string::npos) << text;
  // Truncated networks: refused, naming the file, on --resume too.
  std::filesystem::resize_file(ckpt + "/learner/networks.pt", 1000);
  std::tie(code, text) =
      output("train " + scene + " --agent dhea_mecd --episodes 4 --seed 6 --resume --out " + out + kSmall);
  EXPECT_EQ(code, 2);
  EXPECT_NE(text.find("networks.pt"), std::string::npos) << text;
  // A folder that is no checkpoint, and a plain file.
  std::tie(code, text) = output(eval + " --checkpoint " + dir.string());
  EXPECT_EQ(code, 2) << text;
  std::tie(code, text) = output(eval + " --checkpoint " + ckpt + "/manifest.json");
  EXPECT_EQ(code, 2) << text;
}

TEST(DheaMecdTraining, ExpertUsageSumsToKAndCheckpointsEvaluateGreedily) {
  const auto dir = tempDir("dhea-eval");
  const std::string scene = sourcePath("scenes/small_open.yaml");
  const std::string out = (dir / "train").string();
  ASSERT_EQ(run("train " + scene + " --agent dhea_mecd --episodes 2 --seed 5 --out " + out + kSmall), 0);
  std::istringstream csv(readFile(out + "/episodes.csv"));
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  std::vector<std::string> names, values;
  for (std::stringstream h(header); h.good();) names.emplace_back(), std::getline(h, names.back(), ',');
  for (std::stringstream r(row); r.good();) values.emplace_back(), std::getline(r, values.back(), ',');
  ASSERT_EQ(names.size(), values.size());
  double usage = 0;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i].rfind("expert_", 0) == 0) usage += std::stod(values[i]);
  EXPECT_NEAR(usage, 2.0, 1e-4) << "each step selects exactly k = 2 experts";

  const std::string eval_a = (dir / "eval_a").string(), eval_b = (dir / "eval_b").string();
  ASSERT_EQ(run("run " + scene + " --agent dhea_mecd --checkpoint " + out +
                "/checkpoints --episodes 2 --seed 9 --out " + eval_a + kSmall),
            0);
  ASSERT_EQ(run("run " + scene + " --agent dhea_mecd --checkpoint " + out +
                "/checkpoints --episodes 2 --seed 9 --out " + eval_b + kSmall),
            0);
  EXPECT_EQ(readFile(eval_a + "/episodes.csv"), readFile(eval_b + "/episodes.csv"))
      << "greedy evaluation is deterministic";
  EXPECT_EQ(run("run " + scene + " --agent greedy --checkpoint " + out + "/checkpoints --episodes 1 --out " +
                (dir / "bad").string()),
            2);
}

TEST(DheaMecdTraining, ThroughTheShieldNoEpisodeEndsOnAWallAndTheInterventionsAreRecorded) {
  // The vehicle starts 10 m from a wall, heading at it at top speed, while the learner explores: alone
  // it leaves the workspace in most episodes; trained through the shield, in none (issue 18).
  const auto dir = tempDir("dhea-shield");
  const std::string scene = sourcePath("scenes/tracking_9d.yaml");
  const std::string start =
      " --set auv.start.position=[140,0,-22] --set auv.start.yaw_deg=0 --set auv.start.speed_mps=2";
  const auto ends = [](const std::string& csv, const char* column) {
    std::stringstream ss(csv);
    std::string line, cell;
    std::getline(ss, line);
    std::vector<std::string> header;
    for (std::stringstream hs(line); std::getline(hs, cell, ',');) header.push_back(cell);
    const auto at = std::find(header.begin(), header.end(), column) - header.begin();
    int sum = 0;
    while (std::getline(ss, line)) {
      std::stringstream rs(line);
      for (long i = 0; std::getline(rs, cell, ','); ++i)
        if (i == at) sum += std::stoi(cell);
    }
    return sum;
  };
  ASSERT_EQ(run("train " + scene + " --agent dhea_mecd --episodes 8 --seed 5 --out " +
                (dir / "alone").string() + start + kSmall),
            0);
  ASSERT_EQ(run("train " + scene + " --agent dhea_mecd --episodes 8 --seed 5 --supervisor rrtconnect --out " +
                (dir / "shielded").string() + start + kSmall),
            0);
  const std::string alone = readFile((dir / "alone" / "episodes.csv").string());
  const std::string shielded = readFile((dir / "shielded" / "episodes.csv").string());
  EXPECT_GE(ends(alone, "out_of_bounds") + ends(alone, "collision"), 4) << alone;
  EXPECT_EQ(ends(shielded, "out_of_bounds"), 0) << shielded;
  EXPECT_EQ(ends(shielded, "collision"), 0) << shielded;
  EXPECT_GE(ends(shielded, "interventions"), 8) << shielded;  // at least one take-over per episode
  EXPECT_NE(readFile((dir / "shielded" / "config.yaml").string()).find("enabled: true"), std::string::npos);
}
