// DHEA-MECD as the paper writes it (`dhea_mecd_paper`): Eq. 26's gate score, Eq. 27's sparse softmax,
// Eq. 28's recurrent expert GRU, Eq. 29's Q_final and Eq. 32's TD target on small hand-computable
// inputs, the GRU state carried across steps (Eq. 24), the per-episode epsilon, and the presets
// (the paper configuration and the ablations). LibTorch on CPU.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <map>

#include "auvlab/env/observation.h"
#include "dhea_mecd_learner.h"
#include "network.h"

using namespace auvlab;
using namespace auvlab::dhea;

namespace {
/// Three experts on a 2-wide z with 2-wide keys: small enough to compute Eq. 26-27 by hand.
NetworkConfig tinyPaperConfig() {
  NetworkConfig c;
  c.z_dim = 2;
  c.key_dim = 2;
  c.experts = 3;
  c.top_k = 2;
  c.expert_hidden = 3;
  c.discrete_actions = 4;
  c.stored_state = true;
  c.normalized_gate = false;
  return c;
}

std::unique_ptr<DheaMecdLearner> paperLearner(std::vector<ParamValue> extra = {}) {
  std::vector<ParamValue> values = {{"dropout", "0", {}}};
  values.insert(values.end(), extra.begin(), extra.end());
  auto learner = std::make_unique<DheaMecdLearner>(
      presetLayout(9), ParamSet(declaredParams("dhea_mecd_paper"), values, "test"), "dhea_mecd_paper");
  learner->applyComputeSettings();  // as a job does
  return learner;
}
}  // namespace

TEST(DheaMecdPaper, GateScoresAndSparseSoftmaxAreEquations26And27) {
  Experts experts(tinyPaperConfig());
  {
    torch::NoGradGuard no_grad;
    experts->gate_w.copy_(torch::tensor({{1.0f, 0.0f}, {0.0f, 2.0f}}));  // W_g
    experts->keys.copy_(torch::tensor({{1.0f, 0.0f}, {0.0f, 1.0f}, {1.0f, 1.0f}}));
    experts->gate_b.copy_(torch::tensor({0.5f, 0.0f, -1.0f}));
  }
  // z = (2, 1): z^T W_g = (2, 2); g_i = z^T W_g k_i + b_i = (2.5, 2, 3). No LayerNorm, no 1/sqrt(d).
  const torch::Tensor z = torch::tensor({{2.0f, 1.0f}});
  const torch::Tensor g = experts->scores(z);
  EXPECT_NEAR(g[0][0].item<double>(), 2.5, 1e-6);
  EXPECT_NEAR(g[0][1].item<double>(), 2.0, 1e-6);
  EXPECT_NEAR(g[0][2].item<double>(), 3.0, 1e-6);
  // Omega = Top-2 = {2, 0}; alpha_i = exp(g_i) / (exp(3) + exp(2.5)), alpha_1 = 0.
  const torch::Tensor alpha = experts->weights(z);
  const double denominator = std::exp(3.0) + std::exp(2.5);
  EXPECT_NEAR(alpha[0][0].item<double>(), std::exp(2.5) / denominator, 1e-6);
  EXPECT_EQ(alpha[0][1].item<double>(), 0.0);
  EXPECT_NEAR(alpha[0][2].item<double>(), std::exp(3.0) / denominator, 1e-6);
}

TEST(DheaMecdPaper, RecurrentGruIsTorchsGruCell) {
  torch::manual_seed(11);
  const int64_t H = 16;
  torch::nn::GRUCell reference(10, H);
  for (const int64_t rows : {2, 500}) {  // the one-op tanh and the sigmoid form
    const torch::Tensor x = 2.0 * torch::randn({rows, 10}), h = torch::randn({rows, H});
    const torch::Tensor gi = torch::addmm(reference->bias_ih, x, reference->weight_ih.t());
    const torch::Tensor gh = torch::addmm(reference->bias_hh, h, reference->weight_hh.t());
    EXPECT_TRUE(torch::allclose(recurrentGru(gi, gh, h, H), reference(x, h), 1e-5, 1e-6)) << rows;
  }
}

TEST(DheaMecdPaper, ExpertValuesAreEquation28AndQFinalIsEquation29) {
  // Each expert: h_t = GRU_i([z; c], h_{t-1}) (torch's GRU cell with expert i's weights), then
  // MLP_i(h_t) + P_i(z) + b_i^E; Q_final = sum over Omega of alpha_i Q_i.
  torch::manual_seed(12);
  const NetworkConfig c = tinyPaperConfig();
  Experts experts(c);
  torch::NoGradGuard no_grad;
  const int64_t B = 5, H = c.expert_hidden;
  const torch::Tensor z = torch::randn({B, c.z_dim}), a = torch::rand({B, 4}) * 2 - 1;
  const torch::Tensor h_prev = torch::randn({c.experts, B, H});
  torch::Tensor h_out, alpha;
  const ExpertState state{h_prev, &h_out};
  const torch::Tensor q_final = experts->forward(z, a, &alpha, &state);
  const torch::Tensor x = torch::cat({z, a}, 1);
  torch::Tensor expected = torch::zeros({B, c.discrete_actions});
  for (int64_t i = 0; i < c.experts; ++i) {
    torch::nn::GRUCell cell(c.z_dim + 4, H);
    cell->weight_ih.copy_(experts->w_ih[i].t());
    cell->weight_hh.copy_(experts->w_hh[i].t());
    cell->bias_ih.copy_(experts->b_ih[i]);
    cell->bias_hh.copy_(experts->b_hh[i]);
    const torch::Tensor h = cell(x, h_prev[i]);
    EXPECT_TRUE(torch::allclose(h_out[i], h, 1e-5, 1e-6)) << "expert " << i;
    const torch::Tensor mlp =
        torch::relu(h.matmul(experts->w1[i]) + experts->b1[i]).matmul(experts->w2[i]) + experts->b2[i];
    const torch::Tensor perception =
        torch::tanh(z * experts->p_scale[i] + experts->p_shift[i]).matmul(experts->p_w[i]);
    const torch::Tensor q_i = mlp + perception + experts->bias[i];
    expected += alpha.select(1, i).unsqueeze(1) * q_i;
  }
  EXPECT_TRUE(torch::allclose(q_final, expected, 1e-5, 1e-5)) << (q_final - expected).abs().max();
}

TEST(DheaMecdPaper, DefaultsAreThePapersChoices) {
  const ParamSet p(declaredParams("dhea_mecd_paper"), {}, "test");
  EXPECT_EQ(p.text("recurrent_state"), "stored");  // Eq. 24, 28
  EXPECT_EQ(p.text("gate_score"), "paper");        // Eq. 26
  EXPECT_EQ(p.real("balance_weight"), 0.0);
  EXPECT_FALSE(p.flag("hold_maneuver"));       // Sec. 3.3: four maneuvers
  EXPECT_EQ(p.text("actor_output"), "tanh");   // Eq. 25
  EXPECT_EQ(p.integer("n_step"), 1);           // Eq. 32
  EXPECT_FALSE(p.flag("param_masking"));       // Q over the whole c
  EXPECT_EQ(p.text("target_update"), "soft");  // Algorithm 1
  EXPECT_EQ(p.text("epsilon_unit"), "episode");
  EXPECT_EQ(p.text("space_group"), "preset");  // Sec. 5.1's s_sp: every space feature of the preset
  const ParamSet tuned(declaredParams("dhea_mecd"), {}, "test");
  EXPECT_EQ(tuned.text("space_group"), "bearing");
  EXPECT_EQ(tuned.text("recurrent_state"), "zero");
  EXPECT_TRUE(tuned.flag("hold_maneuver"));
  // The paper prioritizes replay (Eq. 31) and has dropout (Eq. 21-22); the tuned default takes MP-DQN's
  // schedule instead (docs/dhea-mecd.md).
  EXPECT_EQ(p.real("per_alpha"), 0.6);
  EXPECT_EQ(p.real("dropout"), 0.1);
  EXPECT_EQ(p.real("lr_actor"), 1e-3);
  EXPECT_EQ(tuned.real("per_alpha"), 0.0);
  EXPECT_EQ(tuned.real("dropout"), 0.0);
  EXPECT_EQ(tuned.real("lr_actor"), 1e-4);
  EXPECT_EQ(p.real("lr_experts"), 1e-3);  // Table 1's alpha
  EXPECT_EQ(tuned.real("lr_experts"), 3e-4);
  EXPECT_EQ(tuned.text("target_update"), "soft");
  EXPECT_EQ(tuned.real("balance_weight"), 0.0);
  // Table 1 and the shared choices, in every preset, each name declared once.
  for (const DheaPreset& preset : presets()) {
    const std::vector<ParamDecl> decls = declaredParams(preset.alias);
    for (std::size_t i = 0; i < decls.size(); ++i)
      for (std::size_t j = 0; j < i; ++j) EXPECT_NE(decls[i].name, decls[j].name);
    const ParamSet set(decls, {}, "test");
    EXPECT_EQ(set.integer("warmup_steps"), 1000);
    EXPECT_EQ(set.integer("train_every"), 1);
    EXPECT_EQ(set.integer("gradient_steps"), 1);
    EXPECT_EQ(set.integer("batch_size"), 64);
    EXPECT_EQ(set.integer("buffer_size"), 200000);
    EXPECT_EQ(set.real("gamma"), 0.95);
    EXPECT_EQ(set.integer("experts"), 5);
    EXPECT_EQ(set.integer("top_k"), 2);
  }
}

TEST(DheaMecdPresets, EachAblationIsItsBaseWithOneSwitchFlipped) {
  // The ablations are named presets: the same declarations as dhea_mecd or dhea_mecd_paper with the
  // one switch of the ablation's experiment spelling (`params: {decision: single}`, ...) as default.
  using Values = std::map<std::string, std::string>;
  const auto differing = [](const std::string& alias, const std::string& base) {
    const Values a = ParamSet(declaredParams(alias), {}, "test").values(),
                 b = ParamSet(declaredParams(base), {}, "test").values();
    Values out;
    for (const auto& [name, value] : a)
      if (b.at(name) != value) out[name] = value;
    return out;
  };
  EXPECT_EQ(differing("dhea_single", "dhea_mecd"), (Values{{"decision", "single"}}));
  EXPECT_EQ(differing("dhea_flat", "dhea_mecd"), (Values{{"encoder", "flat"}}));
  EXPECT_EQ(differing("dhea_paper_eps_step", "dhea_mecd_paper"), (Values{{"epsilon_unit", "step"}}));
  EXPECT_GT(differing("dhea_mecd_paper", "dhea_mecd").size(), 10u);
  EXPECT_THROW(declaredParams("dhea_none"), ConfigError);
}

TEST(DheaMecdPaper, GruStateIsCarriedAcrossStepsAndResetAtEpisodeStart) {
  auto learner = paperLearner();
  learner->setTraining(false);
  EXPECT_EQ(learner->stateDim(), 64 + 5 * 64);
  const std::vector<double> obs = {0.2, 0.7, 0.4, 0.9, 0.1, 0.6, 0.3, 0.5, 0.8};
  const HybridAction first = learner->act(obs), second = learner->act(obs);
  EXPECT_NE(first.c, second.c) << "the same observation from another GRU state gives another c";
  learner->resetState();
  const HybridAction again = learner->act(obs);
  EXPECT_EQ(first.c, again.c);
  EXPECT_EQ(first.d, again.d);
  EXPECT_LT(first.d, 4) << "four maneuvers, no hold";
  // Control: zero-state GRUs see only the observation.
  auto zero = paperLearner({{"recurrent_state", "zero", {}}});
  zero->setTraining(false);
  EXPECT_EQ(zero->act(obs).c, zero->act(obs).c);
}

TEST(DheaMecdPaper, TdTargetIsRewardPlusDiscountedMaxOfTargetQ) {
  // Right after construction the target networks equal the online ones, so Eq. 32's target is
  // r + gamma * max_d Q_final(z', d, c(z')) with the online Q of the same (zero) state.
  auto learner = paperLearner();
  const std::vector<double> next = {0.5, 0.1, 0.9, 0.3, 0.3, 0.8, 0.2, 0.6, 0.4};
  learner->resetState();
  const std::vector<double> q = learner->qValues(next);
  ASSERT_EQ(q.size(), 4u);
  const double max_q = *std::max_element(q.begin(), q.end());
  EXPECT_NEAR(learner->tdTarget(next, 0.3, 0.95), 0.3 + 0.95 * max_q, 1e-5);
  EXPECT_NEAR(learner->tdTarget(next, -1.0, 0.0), -1.0, 1e-6) << "terminal: y = r";
}

TEST(DheaMecdPaper, RefusesAManeuverOutsideItsFour) {
  auto learner = paperLearner();
  learner->setTraining(true);
  std::vector<double> obs(9, 0.5);
  Transition t;
  t.observation = &obs;
  t.next_observation = &obs;
  t.action.d = static_cast<int>(Maneuver::Hold);
  EXPECT_THROW(learner->observe(t), std::invalid_argument);
  t.action.d = static_cast<int>(Maneuver::Brake);
  EXPECT_NO_THROW(learner->observe(t));
}

TEST(DheaMecdPaper, EpsilonDecaysPerTrainingEpisode) {
  auto learner = paperLearner();
  learner->setTraining(true);
  EXPECT_DOUBLE_EQ(learner->epsilon(), 1.0);
  for (int i = 0; i < 50; ++i) learner->episodeStats();
  EXPECT_NEAR(learner->epsilon(), std::exp(-0.0002 * 50), 1e-12);
  learner->setTraining(false);  // evaluation episodes do not count
  learner->episodeStats();
  EXPECT_NEAR(learner->epsilon(), std::exp(-0.0002 * 50), 1e-12);
}
