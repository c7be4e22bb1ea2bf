// The DHEA-MECD networks (paper Sec. 5.1-5.2): shapes for every feature preset, 6 heads over 4 tokens,
// Top-k gating, and the gradient masking of Eq. 34. LibTorch on CPU, no mocks.
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "auvlab/env/observation.h"
#include "dhea_reference.h"
#include "encoder_grouping.h"
#include "network.h"
#include "recurrent_gru_kernel.h"

using namespace auvlab;
using namespace auvlab::dhea;

namespace {
/// Random non-zero biases and affine parameters (a module starts with zeros and ones there), so that
/// every term of a written-out kernel's backward is exercised when it is compared with the op-by-op form.
void perturbParameters(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (auto& p : module.parameters()) p.add_(torch::randn(p.sizes()) * 0.1);
}

NetworkConfig configFor(int preset) {
  const ObservationLayout layout = presetLayout(preset);
  NetworkConfig c;
  c.group_sizes = encoderGrouping(layout, SpaceGroup::Preset).sizes;
  return c;
}
}  // namespace

class PresetShapes : public testing::TestWithParam<int> {};

TEST_P(PresetShapes, EveryStageHasItsShape) {
  torch::manual_seed(1);
  const NetworkConfig c = configFor(GetParam());
  DheaEncoder encoder(c);
  Actor actor(c);
  Experts experts(c);
  const int B = 7;
  const torch::Tensor s = torch::rand({B, c.observationDim()});
  const torch::Tensor T = reference::tokens(*encoder, s);
  EXPECT_EQ(T.sizes(), (std::vector<int64_t>{4, B, c.token_dim}));  // 4 tokens
  EXPECT_EQ(encoder->attention->heads, 6);
  const torch::Tensor z = encoder(s);
  EXPECT_EQ(z.sizes(), (std::vector<int64_t>{B, c.z_dim}));
  const torch::Tensor a = actor(z.detach());  // the actor reads the detached z (Eq. 35 trains it alone)
  EXPECT_EQ(a.sizes(), (std::vector<int64_t>{B, 4}));
  EXPECT_LT(a.abs().max().item<double>(), 1.0);  // tanh output in (-1, 1)
  EXPECT_EQ(experts->expertValues(z, a).sizes(), (std::vector<int64_t>{c.experts, B, c.discrete_actions}));
  torch::Tensor alpha;
  EXPECT_EQ(experts(z, a, &alpha).sizes(), (std::vector<int64_t>{B, c.discrete_actions}));
  EXPECT_EQ(alpha.sizes(), (std::vector<int64_t>{B, c.experts}));
}

INSTANTIATE_TEST_SUITE_P(Presets, PresetShapes, testing::Values(9, 18, 27, 36));

TEST(Gating, ExactlyKExpertsCarryWeightAndWeightsSumToOne) {
  torch::manual_seed(2);
  for (int k : {1, 2, 3}) {
    NetworkConfig c = configFor(36);
    c.top_k = k;
    Experts experts(c);
    const torch::Tensor z = torch::randn({64, c.z_dim});
    const torch::Tensor alpha = experts->weights(z);
    EXPECT_TRUE(torch::equal((alpha > 0).sum(1), torch::full({64}, k, torch::kLong))) << "k " << k;
    EXPECT_TRUE(torch::allclose(alpha.sum(1), torch::ones({64}), 1e-6, 1e-6));
    // The selected experts are those with the k highest scores (Eq. 26).
    const auto top = experts->scores(z).topk(k, 1);
    EXPECT_TRUE(torch::all(alpha.gather(1, std::get<1>(top)) > 0).item<bool>());
    // Q_final is the alpha-weighted sum of the expert values (Eq. 29).
    const torch::Tensor a = torch::rand({64, 4}) * 2 - 1;
    torch::Tensor w;
    const torch::Tensor q = experts(z, a, &w);
    const torch::Tensor manual = torch::einsum("bn,nbd->bd", {w, experts->expertValues(z, a)});
    EXPECT_TRUE(torch::allclose(q, manual, 1e-5, 1e-5));
  }
}

TEST(Gating, GradientsReachOnlyTheSelectedExperts) {
  // Eq. 34: after a backward pass of the TD loss, an expert selected for no sample of the batch has
  // exactly zero gradient in every parameter of its own.
  torch::manual_seed(3);
  NetworkConfig c = configFor(18);
  c.experts = 6;
  c.top_k = 2;
  Experts experts(c);
  // A batch of one sample: exactly two experts are selected.
  const torch::Tensor z = torch::randn({1, c.z_dim});
  const torch::Tensor a = torch::rand({1, 4});
  const torch::Tensor q = experts(z, a).index({torch::indexing::Slice(), 2});
  (q - 1.0).pow(2).mean().backward();
  const torch::Tensor selected = experts->weights(z).squeeze(0) > 0;
  ASSERT_EQ(selected.sum().item<int64_t>(), 2);
  for (const auto* name :
       {"w_ih", "b_ih", "b_hh", "w1", "b1", "w2", "b2", "p_scale", "p_shift", "p_w", "bias"}) {
    const torch::Tensor grad = experts->named_parameters()[name].grad();
    ASSERT_TRUE(grad.defined()) << name;
    for (int i = 0; i < c.experts; ++i) {
      const double norm = grad[i].abs().sum().item<double>();
      if (selected[i].item<bool>())
        EXPECT_GT(norm, 0.0) << name << " expert " << i;
      else
        EXPECT_EQ(norm, 0.0) << name << " expert " << i;
    }
  }
  // Unselected experts' keys get no gradient either (the sparse softmax is over Omega only).
  const torch::Tensor key_grad = experts->keys.grad();
  for (int i = 0; i < c.experts; ++i) {
    if (!selected[i].item<bool>()) {
      EXPECT_EQ(key_grad[i].abs().sum().item<double>(), 0.0) << "key " << i;
    }
  }
}

TEST(Encoder, SelfAttentionComputesWhatTorchsMultiheadAttentionComputes) {
  // Our attention (Eq. 18-20) against LibTorch's reference implementation with the same weights: the
  // output, and the gradients of our hand-written backward against autograd through the reference.
  torch::manual_seed(4);
  SelfAttention ours(48, 6);
  torch::nn::MultiheadAttention reference(torch::nn::MultiheadAttentionOptions(48, 6));
  {
    torch::NoGradGuard guard;
    reference->in_proj_weight.copy_(ours->in_proj->weight);
    reference->in_proj_bias.copy_(ours->in_proj->bias);
    reference->out_proj->weight.copy_(ours->out_proj->weight);
    reference->out_proj->bias.copy_(ours->out_proj->bias);
  }
  const torch::Tensor T = torch::randn({4, 5, 48});
  const torch::Tensor T_ours = T.clone().requires_grad_(true), T_ref = T.clone().requires_grad_(true);
  const torch::Tensor y = ours(T_ours), y_ref = std::get<0>(reference(T_ref, T_ref, T_ref));
  EXPECT_TRUE(torch::allclose(y, y_ref, 1e-5, 1e-5));
  const torch::Tensor upstream = torch::randn(y.sizes());
  (y * upstream).sum().backward();
  (y_ref * upstream).sum().backward();
  EXPECT_TRUE(torch::allclose(T_ours.grad(), T_ref.grad(), 1e-4, 1e-5));
  EXPECT_TRUE(torch::allclose(ours->in_proj->weight.grad(), reference->in_proj_weight.grad(), 1e-4, 1e-5));
  EXPECT_TRUE(torch::allclose(ours->in_proj->bias.grad(), reference->in_proj_bias.grad(), 1e-4, 1e-5));
}

TEST(Encoder, DropoutKeepsOneMinusPScaledAndIsSeeded) {
  const torch::Tensor x = torch::ones({4, 64, 96}, torch::requires_grad());
  at::Generator generator = at::make_generator<at::CPUGeneratorImpl>(9);
  const torch::Tensor y = fastDropout(x, 0.1, true, generator);
  // Kept elements are scaled by 1 / (1 - p), dropped ones are zero.
  const torch::Tensor kept = y.detach() != 0;
  EXPECT_TRUE(torch::allclose(y.detach().masked_select(kept), torch::full({1}, 1.0 / 0.9), 1e-6, 0));
  // The kept share is Binomial(n, 0.9): within 5 standard deviations of 0.9 n.
  const double n = static_cast<double>(x.numel()), n_kept = kept.sum().item<double>();
  EXPECT_NEAR(n_kept, 0.9 * n, 5.0 * std::sqrt(n * 0.9 * 0.1));
  // Neighbouring elements are independent: dropped pairs occur as often as p^2 says.
  const torch::Tensor dropped = ~kept.flatten();
  const double pairs =
      (dropped.narrow(0, 0, x.numel() - 1) & dropped.narrow(0, 1, x.numel() - 1)).sum().item<double>();
  EXPECT_NEAR(pairs, 0.01 * n, 5.0 * std::sqrt(n * 0.01));
  // The gradient is the mask; the same seed gives the same mask, the stream's next draw another mask,
  // and torch's default generator plays no part.
  y.sum().backward();
  EXPECT_TRUE(torch::equal(x.grad(), y.detach()));
  generator.set_current_seed(9);
  torch::manual_seed(10);
  EXPECT_TRUE(torch::equal(fastDropout(x, 0.1, true, generator), y));
  EXPECT_FALSE(torch::equal(fastDropout(x, 0.1, true, generator), y));
  EXPECT_TRUE(torch::equal(fastDropout(x, 0.1, false, generator), x));
}

TEST(Encoder, FlatAblationSkipsEncodersAndAttention) {
  NetworkConfig c = configFor(36);
  c.flat_encoder = true;
  const Encoder encoder = makeEncoder(c);
  EXPECT_NE(dynamic_cast<FlatEncoderImpl*>(encoder.get()), nullptr);
  EXPECT_EQ(encoder->forward(torch::rand({3, 36})).sizes(), (std::vector<int64_t>{3, c.z_dim}));
  for (const auto& p : encoder->named_parameters()) EXPECT_EQ(p.key().rfind("flat", 0), 0u) << p.key();
}

TEST(Encoder, StartsWithZeroLinearBiasesAndReadsTheCenteredObservation) {
  NetworkConfig c = configFor(18);
  c.dropout = 0;
  torch::manual_seed(3);
  DheaEncoder tuned(c);
  int linear_biases = 0;
  for (const auto& m : tuned->modules(false))
    if (auto* linear = m->as<torch::nn::Linear>()) {
      EXPECT_EQ(linear->bias.abs().max().item<float>(), 0.0f);
      ++linear_biases;
    }
  EXPECT_GE(linear_biases, 15) << "every encoder, token, attention, feed-forward and projection layer";
  // The same weights with LibTorch's initial biases and the [0, 1] observation: the tuned encoder on s
  // is that encoder, its biases zeroed, on 2 s - 1.
  c.zero_bias_init = false;
  c.centered_input = false;
  torch::manual_seed(3);
  DheaEncoder as_written(c);
  EXPECT_GT(as_written->ffn1->bias.abs().max().item<float>(), 0.0f);
  {
    torch::NoGradGuard no_grad;
    for (const auto& m : as_written->modules(false))
      if (auto* linear = m->as<torch::nn::Linear>()) linear->bias.zero_();
  }
  tuned->eval();
  as_written->eval();
  const torch::Tensor s = torch::rand({5, 18});
  EXPECT_TRUE(torch::allclose(tuned(s), as_written(s * 2.0 - 1.0), 1e-5, 1e-6));
  EXPECT_FALSE(torch::allclose(tuned(s), as_written(s), 1e-3, 1e-3));
}

/// The names of the features encoder group g reads under `grouping`.
std::vector<std::string> groupFeatures(const ObservationLayout& layout, const EncoderGrouping& grouping,
                                       int g) {
  std::vector<std::string> names;
  int first = 0;
  for (int k = 0; k < g; ++k) first += grouping.sizes[static_cast<std::size_t>(k)];
  for (int i = first; i < first + grouping.sizes[static_cast<std::size_t>(g)]; ++i) {
    const int64_t column = grouping.order.empty() ? i : grouping.order[static_cast<std::size_t>(i)];
    names.emplace_back(featureInfo(layout.features[static_cast<std::size_t>(column)]).name);
  }
  return names;
}

TEST(EncoderGrouping, BearingKeepsTheTargetBearingInTheSpaceGroupAndMovesTheRestToTheBarrierGroup) {
  using Names = std::vector<std::string>;
  const ObservationLayout l36 = presetLayout(36);
  const EncoderGrouping bearing = encoderGrouping(l36, SpaceGroup::Bearing);
  const EncoderGrouping l36_preset = encoderGrouping(l36, SpaceGroup::Preset);
  EXPECT_EQ(bearing.sizes, (std::array<int, 4>{3, 8, 21, 4}));
  EXPECT_EQ(groupFeatures(l36, bearing, 0), (Names{"tgt1_bx", "tgt1_by", "tgt1_bz"}));
  Names barrier = groupFeatures(l36, l36_preset, 2);
  for (const char* moved : {"auv_x", "auv_y", "auv_z", "tgt1_dist", "tgt2_bx", "tgt2_by", "tgt2_bz",
                            "tgt2_dist", "captured_frac"})
    barrier.emplace_back(moved);
  EXPECT_EQ(groupFeatures(l36, bearing, 2), barrier);
  EXPECT_EQ(groupFeatures(l36, bearing, 1), groupFeatures(l36, l36_preset, 1));
  EXPECT_EQ(groupFeatures(l36, bearing, 3), groupFeatures(l36, l36_preset, 3));
  // Every preset: a permutation of the observation's columns, or none where s_sp is the bearing already.
  for (int preset : {9, 18, 27, 36}) {
    const ObservationLayout layout = presetLayout(preset);
    const EncoderGrouping g = encoderGrouping(layout, SpaceGroup::Bearing);
    EXPECT_EQ(g.sizes[0], 3) << preset;
    EXPECT_EQ(g.sizes[0] + g.sizes[1] + g.sizes[2] + g.sizes[3], layout.dim()) << preset;
    std::vector<int64_t> sorted = g.order;
    std::sort(sorted.begin(), sorted.end());
    std::vector<int64_t> identity(sorted.size());
    std::iota(identity.begin(), identity.end(), 0);
    EXPECT_EQ(sorted, identity) << preset;
    EXPECT_EQ(g.order.empty(), preset == 9) << preset;
    const EncoderGrouping as_preset = encoderGrouping(layout, SpaceGroup::Preset);
    EXPECT_EQ(as_preset.sizes, layout.size) << preset;
    EXPECT_TRUE(as_preset.order.empty()) << preset;
  }
}

TEST(Encoder, ReadsTheObservationInItsInputOrder) {
  // An encoder with an input order on s is the encoder without one on s's columns in that order, in
  // both forms (the written-out node and the op-by-op reference).
  const ObservationLayout layout = presetLayout(36);
  const EncoderGrouping grouping = encoderGrouping(layout, SpaceGroup::Bearing);
  for (const bool fused : {true, false}) {
    NetworkConfig c;
    c.group_sizes = grouping.sizes;
    c.dropout = 0;
    torch::manual_seed(5);
    DheaEncoder plain(c);
    c.input_order = grouping.order;
    torch::manual_seed(5);
    DheaEncoder ordered(c);
    const auto encode = [fused](DheaEncoder& e, const torch::Tensor& x) {
      return fused ? e(x) : reference::encode(*e, x);
    };
    plain->eval();
    ordered->eval();
    const torch::Tensor s = torch::rand({6, 36});
    const torch::Tensor reordered = s.index_select(1, torch::tensor(grouping.order, torch::kInt64));
    EXPECT_TRUE(torch::equal(encode(ordered, s), encode(plain, reordered))) << fused;
    EXPECT_FALSE(torch::allclose(encode(ordered, s), encode(plain, s), 1e-3, 1e-3)) << fused;
  }
}

namespace {
/// One pass of `encoder` on s (the written-out node, or the op-by-op reference), its dropout generator
/// reset to a fixed seed, with the loss sum(z * w) backpropagated when the pass records: z, every
/// parameter's gradient and every buffer afterwards.
struct EncoderPass {
  torch::Tensor z;
  std::vector<torch::Tensor> grads, buffers;
};
EncoderPass runEncoder(DheaEncoder& encoder, const torch::Tensor& s, const torch::Tensor& w, bool record,
                       bool fused) {
  const auto encode = [&] { return fused ? encoder(s) : reference::encode(*encoder, s); };
  encoder->generator.set_current_seed(77);
  for (auto& p : encoder->parameters()) p.mutable_grad() = torch::Tensor();
  EncoderPass out;
  if (record) {
    out.z = encode();
    (out.z * w).sum().backward();
    for (const auto& p : encoder->parameters()) out.grads.push_back(p.grad().clone());
  } else {
    torch::NoGradGuard no_grad;
    out.z = encode();
  }
  for (const auto& b : encoder->buffers()) out.buffers.push_back(b.clone());
  return out;
}
}  // namespace

class FusedEncoder : public testing::TestWithParam<int> {};

TEST(FusedEncoderInput, CentersTheObservationAsTheTwoOpsDo) {
  // centeredInput's loop against s * 2 - 1 as LibTorch's ops round it, bit for bit.
  torch::manual_seed(9);
  const torch::Tensor s = torch::rand({64, 37});
  EXPECT_TRUE(torch::equal(kernels::centeredInput(s), s * 2.0 - 1.0));
}

TEST_P(FusedEncoder, ComputesWhatTheOpByOpEncoderComputesWithItsGradientsAndStatistics) {
  // The encoder as one autograd node (fused_encoder.h) against the op-by-op reference (dhea_reference.h): z,
  // the gradient of every parameter, BatchNorm's running statistics and batch count, in training mode
  // (dropout drawn from the encoder's generator, batch statistics) and in evaluation mode, with and
  // without recording. Random non-zero biases and affine parameters, so that every term is exercised.
  const NetworkConfig c = configFor(GetParam());
  torch::manual_seed(5);
  DheaEncoder encoder(c);
  encoder->generator = at::make_generator<at::CPUGeneratorImpl>(77);
  perturbParameters(*encoder);
  std::vector<torch::Tensor> initial_buffers;
  for (const auto& b : encoder->buffers()) initial_buffers.push_back(b.clone());
  const auto restoreBuffers = [&] {
    torch::NoGradGuard no_grad;
    const auto buffers = encoder->buffers();
    for (std::size_t i = 0; i < buffers.size(); ++i) buffers[i].copy_(initial_buffers[i]);
  };
  const auto params = encoder->named_parameters();
  for (const int B : {64, 7}) {
    const torch::Tensor s = torch::rand({B, c.observationDim()}), w = torch::randn({B, c.z_dim});
    for (const bool training : {true, false})
      for (const bool record : {true, false}) {
        SCOPED_TRACE(testing::Message() << "B " << B << (training ? " training" : " eval")
                                        << (record ? " recorded" : " not recorded"));
        training ? encoder->train() : encoder->eval();
        restoreBuffers();
        const EncoderPass fused = runEncoder(encoder, s, w, record, true);
        restoreBuffers();
        const EncoderPass reference = runEncoder(encoder, s, w, record, false);
        // Equal up to float rounding (the summation orders differ): within 1e-5 of the largest entry.
        const auto relativeError = [](const torch::Tensor& a, const torch::Tensor& b) {
          return (a - b).abs().max().item<double>() / std::max(b.abs().max().item<double>(), 1e-6);
        };
        EXPECT_LT(relativeError(fused.z, reference.z), 1e-5);
        ASSERT_EQ(fused.grads.size(), reference.grads.size());
        for (std::size_t i = 0; i < fused.grads.size(); ++i)
          EXPECT_LT(relativeError(fused.grads[i], reference.grads[i]), 1e-5) << params[i].key();
        for (std::size_t i = 0; i < fused.buffers.size(); ++i)
          EXPECT_TRUE(torch::allclose(fused.buffers[i].to(torch::kDouble),
                                      reference.buffers[i].to(torch::kDouble), 1e-5, 1e-6))
              << "buffer " << i;
        if (training) {
          EXPECT_FALSE(torch::equal(fused.buffers[0], initial_buffers[0])) << "the running mean moved";
        }
      }
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, FusedEncoder, testing::Values(9, 36));

namespace {
/// Q_final and alpha with their upstream weights' gradients in z and every parameter.
struct ExpertsPass {
  torch::Tensor q, alpha, z_grad;
  std::vector<torch::Tensor> grads;
};

ExpertsPass runExperts(Experts& experts, const torch::Tensor& z_in, const torch::Tensor& c,
                       const torch::Tensor& w_q, const torch::Tensor& w_alpha, bool fused) {
  for (auto& p : experts->parameters()) p.mutable_grad() = torch::Tensor();
  const torch::Tensor z = z_in.detach().clone().requires_grad_(true);
  ExpertsPass out;
  out.q = fused ? experts->forward(z, c, &out.alpha) : reference::qFinal(*experts, z, c, &out.alpha);
  ((out.q * w_q).sum() + (out.alpha * w_alpha).sum()).backward();
  out.z_grad = z.grad();
  for (const auto& p : experts->parameters()) out.grads.push_back(p.grad());
  return out;
}

double relativeError(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>() / std::max(b.abs().max().item<double>(), 1e-6);
}
}  // namespace

class FusedExperts : public testing::TestWithParam<std::tuple<bool, int, int>> {};

TEST_P(FusedExperts, ComputeWhatTheOpByOpExpertsComputeWithTheirGradients) {
  // The gate and the experts written out with sparse routing (fused_experts.h) against the op-by-op
  // reference (dhea_reference.h): Q_final and alpha with the gradients of z and of every parameter (upstream
  // weights on both outputs, so the balance term's path through alpha is exercised too), MP-DQN's masked Q
  // without autograd, and Q of the taken maneuver with dQ/dc. Random non-zero biases, parameters given and
  // masked, batches of 64 and 7; the gate as written or normalized; N experts with k selected.
  const auto [normalized, N, k] = GetParam();
  NetworkConfig c = configFor(18);
  c.normalized_gate = normalized;
  c.experts = N;
  c.top_k = k;
  torch::manual_seed(8);
  Experts experts(c);
  perturbParameters(*experts);
  const auto params = experts->named_parameters();
  for (const int64_t B : {64, 7}) {
    const torch::Tensor z = torch::randn({B, c.z_dim}), action = torch::rand({B, c.action_params}) * 2 - 1;
    const torch::Tensor d = torch::randint(c.discrete_actions, {B}, torch::kInt64);
    const torch::Tensor masked = action * torch::one_hot(d, c.discrete_actions).narrow(1, 0, c.action_params);
    const torch::Tensor w_q = torch::randn({B, c.discrete_actions}), w_alpha = torch::randn({B, N});
    for (const torch::Tensor& input : {action, masked}) {
      SCOPED_TRACE(testing::Message() << "B " << B << (input.equal(action) ? " given c" : " masked c"));
      const ExpertsPass fused = runExperts(experts, z, input, w_q, w_alpha, true);
      const ExpertsPass reference = runExperts(experts, z, input, w_q, w_alpha, false);
      EXPECT_LT(relativeError(fused.q, reference.q), 1e-5);
      EXPECT_LT(relativeError(fused.alpha, reference.alpha), 1e-6);
      EXPECT_LT(relativeError(fused.z_grad, reference.z_grad), 1e-5);
      for (std::size_t i = 0; i < fused.grads.size(); ++i) {
        ASSERT_TRUE(fused.grads[i].defined()) << params[i].key();
        EXPECT_LT(relativeError(fused.grads[i], reference.grads[i]), 1e-5) << params[i].key();
      }
    }
    // Q of the taken maneuver (the update's critic pass) as the node's own output, with its gradients.
    const auto takenPass = [&](bool fused) {
      for (auto& p : experts->parameters()) p.mutable_grad() = torch::Tensor();
      const torch::Tensor zz = z.clone().requires_grad_(true);
      const torch::Tensor q =
          fused ? experts->takenQ(zz, masked, d) : reference::takenQ(*experts, zz, masked, d);
      (q * w_q.select(1, 0)).sum().backward();
      std::vector<torch::Tensor> out{q.detach(), zz.grad()};
      for (const auto& p : experts->parameters()) out.push_back(p.grad());
      return out;
    };
    const std::vector<torch::Tensor> taken_fused = takenPass(true), taken_reference = takenPass(false);
    for (std::size_t i = 0; i < taken_fused.size(); ++i)
      EXPECT_LT(relativeError(taken_fused[i], taken_reference[i]), 1e-5) << "takenQ, item " << i;
    // The written-out node adds to .grad in place, as autograd accumulates: a second backward pass (of
    // Q alone) without clearing leaves the sum of both passes' gradients in the same tensor.
    const ExpertsPass once = runExperts(experts, z, masked, w_q, w_alpha, true);
    const torch::Tensor w_ih_once = once.grads[0].clone();
    experts->forward(z, masked).mul(w_q).sum().backward();
    const ExpertsPass q_only = runExperts(experts, z, masked, w_q, torch::zeros_like(w_alpha), false);
    EXPECT_LT(relativeError(once.grads[0], w_ih_once + q_only.grads[0]), 1e-5) << "accumulated in place";
    torch::NoGradGuard no_grad;
    torch::Tensor alpha_fused, alpha_reference;
    const torch::Tensor masked_fused = experts->maskedQ(z, action, &alpha_fused);
    const auto [q_fused, dq_fused] = experts->takenWithParameterGradient(z, action, d);
    const torch::Tensor masked_reference = reference::maskedQ(*experts, z, action, &alpha_reference);
    const auto [q_reference, dq_reference] = reference::takenWithParameterGradient(*experts, z, action, d);
    EXPECT_LT(relativeError(masked_fused, masked_reference), 1e-5);
    EXPECT_TRUE(torch::equal(alpha_fused > 0, alpha_reference > 0));
    EXPECT_LT(relativeError(q_fused, q_reference), 1e-5);
    EXPECT_LT(relativeError(dq_fused, dq_reference), 1e-5);
    EXPECT_GT(dq_fused.abs().sum().item<double>(), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Gates, FusedExperts,
                         testing::Values(std::make_tuple(true, 5, 2), std::make_tuple(false, 5, 2),
                                         std::make_tuple(true, 6, 3), std::make_tuple(true, 1, 1)));

class FusedActor : public testing::TestWithParam<std::tuple<bool, bool>> {};

TEST_P(FusedActor, ComputesWhatTheOpByOpActorComputesWithItsGradients) {
  // The actor written out (fused_actor.h) against the op-by-op reference (dhea_reference.h): c and every
  // parameter's gradient for an upstream weight on c, with tanh (Eq. 25) or the linear output, reading z or
  // the observation.
  const auto [tanh_output, reads_observation] = GetParam();
  NetworkConfig c = configFor(36);
  c.tanh_actor = tanh_output;
  c.actor_reads_observation = reads_observation;
  torch::manual_seed(9);
  Actor actor(c);
  perturbParameters(*actor);
  const auto params = actor->named_parameters();
  for (const int64_t B : {64, 7}) {
    const torch::Tensor x = torch::randn({B, reads_observation ? c.observationDim() : c.z_dim});
    const torch::Tensor w = torch::randn({B, c.action_params});
    const auto run = [&](bool fused) {
      for (auto& p : actor->parameters()) p.mutable_grad() = torch::Tensor();
      const torch::Tensor out = fused ? actor(x) : reference::act(*actor, x);
      (out * w).sum().backward();
      std::vector<torch::Tensor> grads{out.detach()};
      for (const auto& p : actor->parameters()) grads.push_back(p.grad());
      return grads;
    };
    const std::vector<torch::Tensor> fused = run(true), reference = run(false);
    SCOPED_TRACE(testing::Message() << "B " << B);
    EXPECT_LT(relativeError(fused[0], reference[0]), 1e-5) << "c";
    for (std::size_t i = 1; i < fused.size(); ++i) {
      const std::string name = params[i - 1].key();
      if (name == "gru.weight_hh") {  // a zero state never reads W_hh
        EXPECT_FALSE(reference[i].defined());
        continue;
      }
      ASSERT_TRUE(fused[i].defined()) << name;
      EXPECT_LT(relativeError(fused[i], reference[i]), 1e-5) << name;
    }
    torch::NoGradGuard no_grad;  // and without recording, with the GRU's state as acting reads it
    torch::Tensor h_fused, h_reference;
    const torch::Tensor fused_eval = actor->forward(x, torch::Tensor(), &h_fused);
    EXPECT_LT(relativeError(fused_eval, reference::act(*actor, x, torch::Tensor(), &h_reference)), 1e-5);
    EXPECT_LT(relativeError(h_fused, h_reference), 1e-5);
  }
}

INSTANTIATE_TEST_SUITE_P(Outputs, FusedActor, testing::Combine(testing::Bool(), testing::Bool()));

TEST(Experts, ZeroStateGruComputesWhatTorchsGruCellComputes) {
  // The experts' and the actor's GRUs skip W_hh h for h = 0 and compute tanh through a sigmoid; the
  // result must be LibTorch's GRU cell with a zero state, on small (one-op tanh) and large inputs.
  torch::manual_seed(5);
  const int64_t H = 64;
  torch::nn::GRUCell reference(68, H);
  for (const int64_t rows : {3, 400}) {
    const torch::Tensor x = 3.0 * torch::randn({rows, 68});
    const torch::Tensor gates =
        torch::addmm(foldRecurrentBias(reference->bias_ih, reference->bias_hh, recurrentBiasMask(H)), x,
                     reference->weight_ih.t());
    const torch::Tensor ours = zeroStateGru(gates, reference->bias_hh.narrow(0, 2 * H, H), H);
    EXPECT_TRUE(torch::allclose(ours, reference(x, torch::zeros({rows, H})), 1e-5, 1e-6)) << rows;
  }
  // Its backward is written out (one autograd node): the gradients of the input, the input weights and
  // both biases must be autograd's through LibTorch's GRU cell.
  const torch::Tensor x = (3.0 * torch::randn({50, 68})).requires_grad_(true);
  const torch::Tensor gates =
      torch::addmm(foldRecurrentBias(reference->bias_ih, reference->bias_hh, recurrentBiasMask(H)), x,
                   reference->weight_ih.t());
  const torch::Tensor ours = zeroStateGru(gates, reference->bias_hh.narrow(0, 2 * H, H), H);
  const torch::Tensor upstream = torch::randn(ours.sizes());
  const std::vector<torch::Tensor> wrt = {x, reference->weight_ih, reference->bias_ih, reference->bias_hh};
  const auto grads = torch::autograd::grad({(ours * upstream).sum()}, wrt);
  const auto grads_ref = torch::autograd::grad({(reference(x, torch::zeros({50, H})) * upstream).sum()}, wrt);
  for (std::size_t i = 0; i < wrt.size(); ++i)
    EXPECT_TRUE(torch::allclose(grads[i], grads_ref[i], 1e-4, 1e-5))
        << "input " << i << ": " << (grads[i] - grads_ref[i]).abs().max();
  const torch::Tensor wide = 10.0 * torch::randn({100000});
  EXPECT_LT((fastTanh(wide) - torch::tanh(wide)).abs().max().item<double>(), 1e-6);
}

TEST(Experts, ForwardModeParameterGradientEqualsAutograd) {
  // The actor's dQ/dc (Eq. 35) is written out in forward mode; it must equal what autograd computes
  // through the same masked Q_final, for every maneuver including hold.
  torch::manual_seed(6);
  NetworkConfig c = configFor(18);
  Experts experts(c);
  const int64_t B = 40;
  const torch::Tensor z = torch::randn({B, c.z_dim});
  const torch::Tensor action = (2.0 * torch::rand({B, c.action_params}) - 1.0).requires_grad_(true);
  const torch::Tensor d = torch::arange(B) % c.discrete_actions;
  const torch::Tensor masked = action * torch::one_hot(d, c.discrete_actions).narrow(1, 0, c.action_params);
  const torch::Tensor q_ref = experts->forward(z, masked).gather(1, d.unsqueeze(1)).squeeze(1);
  const torch::Tensor grad_ref = torch::autograd::grad({q_ref.sum()}, {action})[0];
  const auto [q, grad] = experts->takenWithParameterGradient(z, action.detach(), d);
  EXPECT_TRUE(torch::allclose(q, q_ref, 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(grad, grad_ref, 1e-4, 1e-6)) << (grad - grad_ref).abs().max();
  EXPECT_GT(grad.abs().sum().item<double>(), 0.0);                                       // not trivially zero
  EXPECT_EQ(grad.index({d == c.discrete_actions - 1}).abs().sum().item<double>(), 0.0);  // hold: no c
}

namespace {
/// A GRU cell's output h and, for an upstream weight on h, the gradients of x, h_prev, W_ih, W_hh,
/// b_ih and b_hh (in torch::nn::GRUCell's layout).
struct GruCellPass {
  torch::Tensor h;
  std::vector<torch::Tensor> grads;
};

GruCellPass referenceGruCell(torch::nn::GRUCell& cell, const torch::Tensor& x, const torch::Tensor& h_prev,
                             const torch::Tensor& upstream) {
  const torch::Tensor xg = x.clone().requires_grad_(true), hg = h_prev.clone().requires_grad_(true);
  const torch::Tensor h = cell(xg, hg);
  const std::vector<torch::Tensor> wrt = {xg,           hg, cell->weight_ih, cell->weight_hh, cell->bias_ih,
                                          cell->bias_hh};
  return {h.detach(), torch::autograd::grad({(h * upstream).sum()}, wrt)};
}

GruCellPass kernelGruCell(torch::nn::GRUCell& cell, const torch::Tensor& x, const torch::Tensor& h_prev,
                          const torch::Tensor& upstream, bool gates_last) {
  // The kernel reads plain buffers: torch's layout as it is, or transposed to the experts' [in, 3H].
  const auto layout = [&](const torch::Tensor& w) { return (gates_last ? w.t() : w).contiguous(); };
  const torch::Tensor w_ih = layout(cell->weight_ih.detach()), w_hh = layout(cell->weight_hh.detach());
  const torch::Tensor b_ih = cell->bias_ih.detach().contiguous(), b_hh = cell->bias_hh.detach().contiguous();
  const int64_t H = cell->options.hidden_size();
  const kernels::GruWeights w{w_ih.data_ptr<float>(),
                              w_hh.data_ptr<float>(),
                              b_ih.data_ptr<float>(),
                              b_hh.data_ptr<float>(),
                              x.size(1),
                              H,
                              gates_last};
  torch::Tensor gh;
  const kernels::RecurrentGruRows act = kernels::recurrentGruForward(w, x, h_prev, &gh);
  std::vector<torch::Tensor> grads = {torch::empty_like(x),    torch::empty_like(h_prev),
                                      torch::zeros_like(w_ih), torch::zeros_like(w_hh),
                                      torch::zeros_like(b_ih), torch::zeros_like(b_hh)};
  const kernels::GruGradients g{grads[2].data_ptr<float>(), grads[3].data_ptr<float>(),
                                grads[4].data_ptr<float>(), grads[5].data_ptr<float>()};
  kernels::recurrentGruBackward(w, g, act, gh, x, h_prev, upstream.contiguous(), grads[0].data_ptr<float>(),
                                grads[1].data_ptr<float>());
  if (gates_last) {
    grads[2] = grads[2].t();
    grads[3] = grads[3].t();
  }
  return {act.h, grads};
}
}  // namespace

TEST(RecurrentGruKernel, ComputesWhatTorchsGruCellComputesWithItsGradients) {
  // The recurrent cell of Eq. 24 and 28 written out (recurrent_gru_kernel.h) against torch::nn::GRUCell
  // op by op: h, and the gradients of x, h_{t-1}, W_ih, W_hh, b_ih and b_hh for a random upstream
  // weight, in both weight layouts, on few and many rows, with inputs large enough to saturate gates.
  // Tolerances: the kernel's tanh is 2 sigmoid(2x) - 1 (within 1e-6 of tanh, the zero-state test) and
  // its GEMMs sum in another order (K = 68 or 64 terms, float32: a few 1e-7 relative); the weights'
  // gradients sum over up to 400 rows, hence rtol 1e-4 with atol 1e-5 as the zero-state cell's test.
  torch::manual_seed(13);
  const int64_t H = 64, in = 68;
  torch::nn::GRUCell cell(in, H);
  for (const bool gates_last : {false, true})
    for (const int64_t rows : {3, 400}) {
      SCOPED_TRACE(testing::Message() << rows << " rows, " << (gates_last ? "[in, 3H]" : "[3H, in]"));
      const torch::Tensor x = 3.0 * torch::randn({rows, in}), h_prev = torch::rand({rows, H}) * 2 - 1;
      const torch::Tensor upstream = torch::randn({rows, H});
      const GruCellPass ours = kernelGruCell(cell, x, h_prev, upstream, gates_last);
      const GruCellPass reference = referenceGruCell(cell, x, h_prev, upstream);
      EXPECT_TRUE(torch::allclose(ours.h, reference.h, 1e-5, 1e-6)) << (ours.h - reference.h).abs().max();
      const char* names[] = {"x", "h_prev", "W_ih", "W_hh", "b_ih", "b_hh"};
      for (std::size_t i = 0; i < ours.grads.size(); ++i) {
        EXPECT_TRUE(torch::allclose(ours.grads[i], reference.grads[i], 1e-4, 1e-5))
            << names[i] << ": " << (ours.grads[i] - reference.grads[i]).abs().max();
        EXPECT_GT(reference.grads[i].abs().sum().item<double>(), 0.0) << names[i];
      }
    }
}

class FusedRecurrentExperts : public testing::TestWithParam<std::tuple<bool, int, int>> {};

TEST_P(FusedRecurrentExperts, ComputeWhatTheOpByOpExpertsComputeFromTheStoredState) {
  // The paper's recurrent experts (stored_state) written out with sparse routing against the op-by-op
  // reference (dhea_reference.h), from a random h_{t-1}: Q_final and alpha with the gradients of z and of
  // every parameter (W_hh among them), the taken maneuver's Q with its gradients, every expert's next state,
  // and Q over the whole c with dQ/dc (reverse mode) against autograd. Tolerances as FusedExperts' (float
  // rounding of other summation orders, relative to the largest entry).
  const auto [normalized, N, k] = GetParam();
  NetworkConfig c = configFor(9);
  c.stored_state = true;
  c.normalized_gate = normalized;
  c.discrete_actions = 4;
  c.experts = N;
  c.top_k = k;
  torch::manual_seed(14);
  Experts experts(c);
  perturbParameters(*experts);
  const auto params = experts->named_parameters();
  for (const int64_t B : {64, 7}) {
    SCOPED_TRACE(testing::Message() << "B " << B);
    const torch::Tensor z = torch::randn({B, c.z_dim}), action = torch::rand({B, c.action_params}) * 2 - 1;
    const torch::Tensor h_prev = torch::rand({N, B, c.expert_hidden}) * 2 - 1;
    const torch::Tensor d = torch::randint(c.discrete_actions, {B}, torch::kInt64);
    const torch::Tensor w_q = torch::randn({B, c.discrete_actions}), w_alpha = torch::randn({B, N});
    const ExpertState state{h_prev};
    const auto run = [&](bool fused, bool taken) {
      for (auto& p : experts->parameters()) p.mutable_grad() = torch::Tensor();
      const torch::Tensor zz = z.clone().requires_grad_(true);
      torch::Tensor alpha;
      torch::Tensor q;
      if (fused) {
        q = taken ? experts->takenQ(zz, action, d, &alpha, &state)
                  : experts->forward(zz, action, &alpha, &state);
      } else {
        q = reference::qFinal(*experts, zz, action, &alpha, &state);
        if (taken) q = q.gather(1, d.unsqueeze(1)).squeeze(1);
      }
      ((q * (taken ? w_q.select(1, 0) : w_q)).sum() + (alpha * w_alpha).sum()).backward();
      std::vector<torch::Tensor> out{q.detach(), alpha.detach(), zz.grad()};
      for (const auto& p : experts->parameters()) out.push_back(p.grad());
      return out;
    };
    for (const bool taken : {false, true}) {
      const std::vector<torch::Tensor> fused = run(true, taken), reference = run(false, taken);
      for (std::size_t i = 0; i < fused.size(); ++i) {
        const std::string what = i < 3 ? std::vector<std::string>{"Q", "alpha", "z"}[i] : params[i - 3].key();
        ASSERT_TRUE(fused[i].defined()) << what;
        EXPECT_LT(relativeError(fused[i], reference[i]), 1e-5) << what << (taken ? " (taken)" : "");
      }
    }
    const auto [q_reference, dq_reference] =
        reference::takenWithActionGradient(*experts, z, action, d, state);
    const auto [q_fused, dq_fused] = experts->takenWithActionGradient(z, action, d, state);
    torch::NoGradGuard no_grad;
    const torch::Tensor next_fused = experts->nextState(z, action, h_prev);
    const torch::Tensor next_reference = reference::nextState(*experts, z, action, h_prev);
    EXPECT_LT(relativeError(next_fused, next_reference), 1e-5) << "h_t";
    EXPECT_GT((next_reference - h_prev).abs().max().item<double>(), 0.1) << "the state moves";
    EXPECT_LT(relativeError(q_fused, q_reference), 1e-5) << "Q";
    EXPECT_LT(relativeError(dq_fused, dq_reference), 1e-5) << "dQ/dc";
    EXPECT_GT((dq_reference != 0).sum().item<int64_t>(), B * c.action_params / 2) << "every column of c";
  }
}

INSTANTIATE_TEST_SUITE_P(Gates, FusedRecurrentExperts,
                         testing::Values(std::make_tuple(false, 5, 2), std::make_tuple(true, 5, 2),
                                         std::make_tuple(false, 6, 3), std::make_tuple(false, 1, 1)));

TEST(FusedActor, StepsFromTheStoredStateAsTheOpByOpActorDoes) {
  // The paper's recurrent actor (Eq. 24 from h_{t-1}) written out against the op-by-op reference: c and
  // every parameter's gradient (W_hh among them) for an upstream weight on c, and without recording,
  // c and h_t as acting reads them.
  NetworkConfig c = configFor(9);
  c.stored_state = true;
  torch::manual_seed(15);
  Actor actor(c);
  perturbParameters(*actor);
  const auto params = actor->named_parameters();
  for (const int64_t B : {64, 1}) {
    SCOPED_TRACE(testing::Message() << "B " << B);
    const torch::Tensor x = torch::randn({B, c.z_dim}), h_prev = torch::rand({B, c.actor_hidden}) * 2 - 1;
    const torch::Tensor w = torch::randn({B, c.action_params});
    const auto run = [&](bool fused) {
      for (auto& p : actor->parameters()) p.mutable_grad() = torch::Tensor();
      const torch::Tensor out = fused ? actor(x, h_prev) : reference::act(*actor, x, h_prev);
      (out * w).sum().backward();
      std::vector<torch::Tensor> grads{out.detach()};
      for (const auto& p : actor->parameters()) grads.push_back(p.grad());
      return grads;
    };
    const std::vector<torch::Tensor> fused = run(true), reference = run(false);
    EXPECT_LT(relativeError(fused[0], reference[0]), 1e-5) << "c";
    for (std::size_t i = 1; i < fused.size(); ++i) {
      ASSERT_TRUE(fused[i].defined()) << params[i - 1].key();
      EXPECT_LT(relativeError(fused[i], reference[i]), 1e-5) << params[i - 1].key();
    }
    torch::NoGradGuard no_grad;
    torch::Tensor h_fused, h_reference;
    const torch::Tensor fused_eval = actor->forward(x, h_prev, &h_fused);
    EXPECT_LT(relativeError(fused_eval, reference::act(*actor, x, h_prev, &h_reference)), 1e-5);
    EXPECT_LT(relativeError(h_fused, h_reference), 1e-5);
  }
}
