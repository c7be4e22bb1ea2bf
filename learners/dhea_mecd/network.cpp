#include "network.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <mutex>

#include "dnnl_gemm.h"
#include "fused_actor.h"
#include "fused_encoder.h"
#include "fused_experts.h"

namespace auvlab::dhea {
namespace F = torch::nn::functional;
using learning::applyLinear;
using learning::batchedMatmul;
using learning::linear;

torch::Tensor fastTanh(const torch::Tensor& x) {
  // tanh(x) = 2 sigmoid(2x) - 1. Debian's LibTorch 1.13 has no vectorized tanh kernel: 245 us against
  // 54 us for sigmoid on 100,000 floats (measured), and the GRUs' candidate gate is the largest
  // elementwise op of an update. Small tensors (an action) keep the one-op tanh: there the number of
  // ops costs more than the arithmetic.
  if (x.numel() < 8192) return torch::tanh(x);
  return torch::sigmoid(x * 2.0).mul(2.0).sub_(1.0);
}

torch::Tensor fastDropout(const torch::Tensor& x, double p, bool training, at::Generator& generator) {
  if (!training || p <= 0.0) return x;
  return x * dropoutMask(x.sizes(), p, generator);
}

torch::Tensor recurrentBiasMask(int64_t hidden) {
  return torch::cat({torch::ones({2 * hidden}), torch::zeros({hidden})});
}

torch::Tensor foldRecurrentBias(const torch::Tensor& b_ih, const torch::Tensor& b_hh,
                                const torch::Tensor& mask) {
  // With h_{t-1} = 0 the reset and update gates see b_ih + b_hh; the candidate gate keeps b_hh apart
  // because it is scaled by r.
  return torch::addcmul(b_ih, b_hh, mask);
}

namespace {
/// A zero-state GRU cell's activations (PyTorch's r, u, n order): ru = sigma(g_r, g_u) [..., 2H] and
/// n = tanh(g_n + r b_hn) [..., H]; the new state is n - u n. One piece for the autograd node, the
/// inference path and the forward-mode derivative.
struct ZeroStateActivations {
  torch::Tensor ru, n;
  ZeroStateActivations(const torch::Tensor& gates, const torch::Tensor& b_hn, int64_t hidden)
      : ru(torch::sigmoid(gates.narrow(-1, 0, 2 * hidden))),
        n(fastTanh(torch::addcmul(gates.narrow(-1, 2 * hidden, hidden), ru.narrow(-1, 0, hidden), b_hn))) {}
  torch::Tensor state(int64_t hidden) const {
    return torch::addcmul(n, ru.narrow(-1, hidden, hidden), n, -1.0);
  }
};

// The zero-state GRU cell as one autograd node with its backward written out: recorded op by op it was
// about twenty nodes (three narrows whose backward each zero-fills a [..., 3H] tensor, the gates'
// sigmoids, the candidate's tanh as a sigmoid, two addcmuls), for the experts' and the actor's GRUs.
struct ZeroStateGruFunction : torch::autograd::Function<ZeroStateGruFunction> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& gates,
                               const torch::Tensor& b_hn, int64_t hidden) {
    const ZeroStateActivations act(gates, b_hn, hidden);
    ctx->save_for_backward({act.ru, act.n, b_hn});
    ctx->saved_data["hidden"] = hidden;
    return act.state(hidden);
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &ru = saved[0], &n = saved[1], &b_hn = saved[2];
    const int64_t H = ctx->saved_data["hidden"].toInt();
    const torch::Tensor r = ru.narrow(-1, 0, H), u = ru.narrow(-1, H, H);
    const torch::Tensor& d_h = grads[0];
    std::vector<int64_t> shape = ru.sizes().vec();
    shape.back() = 3 * H;
    torch::Tensor d_gates = torch::empty(shape, ru.options());
    // h = (1 - u) n: dn = dh (1 - u), du = -dh n; n = tanh(g_n + r b_hn): d(pre) = dn (1 - n^2).
    const torch::Tensor d_n = torch::addcmul(d_h, d_h, u, -1.0);
    torch::Tensor d_pre = d_gates.narrow(-1, 2 * H, H);
    at::addcmul_out(d_pre, d_n, d_n, n * n, -1.0);
    // r and u are sigmoids: d(g) = d(r or u) * s (1 - s); dr = d(pre) b_hn.
    const torch::Tensor ru_slope = torch::addcmul(ru, ru, ru, -1.0);
    torch::Tensor d_r = d_gates.narrow(-1, 0, H), d_u = d_gates.narrow(-1, H, H);
    at::mul_out(d_r, d_pre * b_hn, ru_slope.narrow(-1, 0, H));
    at::mul_out(d_u, d_h * n, ru_slope.narrow(-1, H, H).neg());
    torch::Tensor d_b_hn;
    if (ctx->needs_input_grad(1)) d_b_hn = (d_pre * r).sum_to_size(b_hn.sizes());
    return {d_gates, d_b_hn, torch::Tensor()};
  }
};
}  // namespace

torch::Tensor zeroStateGru(const torch::Tensor& gates, const torch::Tensor& b_hn, int64_t hidden,
                           const torch::Tensor* t_gates, torch::Tensor* t_h) {
  // PyTorch's GRU cell (r, u, n gate order) with h_{t-1} = 0: r = sigma(g_r), u = sigma(g_u),
  // n = tanh(g_n + r * b_hn), h = (1 - u) n + u h_{t-1} = n - u n.
  if (!t_gates && torch::GradMode::is_enabled() && (gates.requires_grad() || b_hn.requires_grad()))
    return ZeroStateGruFunction::apply(gates, b_hn, hidden);
  const ZeroStateActivations act(gates, b_hn, hidden);
  if (t_gates) {  // the same chain differentiated forward: t_x is the derivative of x along the tangent
    const torch::Tensor &ru = act.ru, &n = act.n;
    const torch::Tensor t_ru = ru * (1.0 - ru) * t_gates->narrow(-1, 0, 2 * hidden);
    const torch::Tensor t_r = t_ru.narrow(-1, 0, hidden), t_u = t_ru.narrow(-1, hidden, hidden);
    const torch::Tensor t_n =
        (1.0 - n * n) * torch::addcmul(t_gates->narrow(-1, 2 * hidden, hidden), t_r, b_hn);
    *t_h = t_n * (1.0 - ru.narrow(-1, hidden, hidden)) - t_u * n;
  }
  return act.state(hidden);
}

torch::Tensor recurrentGru(const torch::Tensor& gi, const torch::Tensor& gh, const torch::Tensor& h_prev,
                           int64_t hidden) {
  // r = sigma(gi_r + gh_r), u = sigma(gi_u + gh_u), n = tanh(gi_n + r gh_n), h = (1 - u) n + u h_prev.
  const torch::Tensor ru = torch::sigmoid(gi.narrow(-1, 0, 2 * hidden) + gh.narrow(-1, 0, 2 * hidden));
  const torch::Tensor n = fastTanh(torch::addcmul(gi.narrow(-1, 2 * hidden, hidden), ru.narrow(-1, 0, hidden),
                                                  gh.narrow(-1, 2 * hidden, hidden)));
  return torch::addcmul(n, ru.narrow(-1, hidden, hidden), h_prev - n);
}

ResidualEncoderImpl::ResidualEncoderImpl(int in, int width, int n_layers, bool use_gelu) : gelu(use_gelu) {
  input = register_module("input", torch::nn::Linear(in, width));
  layers = register_module("layers", torch::nn::ModuleList());
  norms = register_module("norms", torch::nn::ModuleList());
  for (int l = 0; l < n_layers; ++l) {
    layers->push_back(torch::nn::Linear(width, width));
    norms->push_back(torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})));
  }
}

torch::Tensor ResidualEncoderImpl::forward(const torch::Tensor& x) {
  torch::Tensor h = applyLinear(*input, x);
  for (std::size_t l = 0; l < layers->size(); ++l) {
    torch::Tensor pre = applyLinear(*layers[l]->as<torch::nn::Linear>(), h);
    torch::Tensor act = gelu ? F::gelu(pre) : torch::relu(pre);
    h = norms[l]->as<torch::nn::LayerNorm>()->forward(h + act);  // Eq. 12 / 14
  }
  return h;
}

MotionEncoderImpl::MotionEncoderImpl(int in, int width, int n_layers) {
  linears = register_module("linears", torch::nn::ModuleList());
  norms = register_module("norms", torch::nn::ModuleList());
  for (int l = 0; l < n_layers; ++l) {
    linears->push_back(torch::nn::Linear(l == 0 ? in : width, width));
    norms->push_back(torch::nn::GroupNorm(torch::nn::GroupNormOptions(8, width)));
  }
}

torch::Tensor MotionEncoderImpl::forward(torch::Tensor x) {
  for (std::size_t l = 0; l < linears->size(); ++l) {
    torch::Tensor pre = applyLinear(*linears[l]->as<torch::nn::Linear>(), x);
    x = norms[l]->as<torch::nn::GroupNorm>()->forward(pre * torch::sigmoid(pre));  // Swish, Eq. 13
  }
  return x;
}

NoiseEncoderImpl::NoiseEncoderImpl(int in, int width, int n_layers) {
  linears = register_module("linears", torch::nn::ModuleList());
  norms = register_module("norms", torch::nn::ModuleList());
  for (int l = 0; l < n_layers; ++l) {
    linears->push_back(torch::nn::Linear(l == 0 ? in : width, width));
    norms->push_back(torch::nn::BatchNorm1d(width));
  }
}

torch::Tensor NoiseEncoderImpl::forward(torch::Tensor x) {
  for (std::size_t l = 0; l < linears->size(); ++l)
    x = norms[l]->as<torch::nn::BatchNorm1d>()->forward(
        torch::relu(applyLinear(*linears[l]->as<torch::nn::Linear>(), x)));
  return x;  // Eq. 15
}

SelfAttentionImpl::SelfAttentionImpl(int d, int h) : dim(d), heads(h) {
  in_proj = register_module("in_proj", torch::nn::Linear(d, 3 * d));
  out_proj = register_module("out_proj", torch::nn::Linear(d, d));
}

namespace {
// softmax(Q K^T / sqrt(d_h)) V for every (sample, head) at once, with its backward written out. The
// operands are the in-projection's output held transposed, [3, heads, d_h, L, B] (rows q/k/v, head,
// channel; columns token, sample): with 4 tokens and d_h = 8 each product is a broadcast multiply and a
// sum over an outer dimension, vectorized over the batch, where bmm would run a 4 x 8 matrix product
// per (sample, head) (measured: the attention took a third of the encoder). The output [n, L * B] is
// the out-projection's input, transposed: no permuted copies on either side, forward or backward.
struct TokenAttention : torch::autograd::Function<TokenAttention> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& qkv_t,
                               int64_t heads, int64_t L, double scale) {
    const int64_t dh = qkv_t.size(0) / 3 / heads, B = qkv_t.size(1) / L;
    const torch::Tensor x = qkv_t.view({3, heads, dh, L, B});
    const torch::Tensor q = x[0], k = x[1], v = x[2];
    const torch::Tensor a =
        torch::softmax((q.unsqueeze(3) * k.unsqueeze(2)).sum(1).mul_(scale), 2);  // [heads, i, j, B]
    ctx->save_for_backward({x, a});
    ctx->saved_data["scale"] = scale;
    return (a.unsqueeze(1) * v.unsqueeze(2)).sum(3).view({heads * dh, L * B});  // [heads, d_h, i, B]
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &x = saved[0], &a = saved[1];
    const torch::Tensor q = x[0], k = x[1], v = x[2];
    const double scale = ctx->saved_data["scale"].toDouble();
    const torch::Tensor d_o = grads[0].contiguous().view(q.sizes());
    torch::Tensor d_x = torch::empty(x.sizes(), x.options());
    torch::Tensor d_q = d_x[0], d_k = d_x[1], d_v = d_x[2];
    const torch::Tensor d_a = (d_o.unsqueeze(3) * v.unsqueeze(2)).sum(1);  // dL/dA [heads, i, j, B]
    at::sum_out(d_v, a.unsqueeze(1) * d_o.unsqueeze(3), {2});              // dV_j = sum_i A_ij dO_i
    // softmax backward over j, with the 1/sqrt(d_h) of the scores folded in
    const torch::Tensor d_s = (a * (d_a - (d_a * a).sum(2, true))).mul_(scale);
    at::sum_out(d_q, d_s.unsqueeze(1) * k.unsqueeze(2), {3});  // dQ_i = sum_j dS_ij K_j
    at::sum_out(d_k, d_s.unsqueeze(1) * q.unsqueeze(3), {2});  // dK_j = sum_i dS_ij Q_i
    return {d_x.view({-1, x.size(3) * x.size(4)}), torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};
}  // namespace

torch::Tensor SelfAttentionImpl::forward(const torch::Tensor& T) {
  const int64_t L = T.size(0), B = T.size(1), dh = dim / heads;
  const torch::Tensor qkv_t = learning::linearToColumns(T, in_proj->weight, in_proj->bias);  // Eq. 18
  const torch::Tensor o_t =
      TokenAttention::apply(qkv_t, heads, L, 1.0 / std::sqrt(static_cast<double>(dh)));         // Eq. 19
  return learning::linearFromColumns(o_t, out_proj->weight, out_proj->bias).view({L, B, dim});  // Eq. 20
}

namespace {
/// Sets every linear layer's bias under `m` to zero (the normalization layers keep theirs).
void zeroLinearBiases(torch::nn::Module& m) {
  torch::NoGradGuard no_grad;
  for (const auto& child : m.modules(/*include_self=*/false))
    if (auto* linear = child->as<torch::nn::Linear>(); linear && linear->bias.defined()) linear->bias.zero_();
}

kernels::Dense denseOf(const torch::nn::LinearImpl& l) {
  return {l.weight, l.bias};
}

kernels::RowNorm normOf(const torch::nn::LayerNormImpl& n) {
  return {n.weight, n.bias, 1, n.options.eps()};
}

kernels::RowNorm normOf(const torch::nn::GroupNormImpl& n) {
  return {n.weight, n.bias, n.options.num_groups(), n.options.eps()};
}

kernels::BatchNorm normOf(const torch::nn::BatchNorm1dImpl& n) {
  return {n.weight,
          n.bias,
          n.running_mean,
          n.running_var,
          n.num_batches_tracked,
          n.options.eps(),
          n.options.momentum().value()};
}

/// A stack's layers and norms (ModuleLists of Linear and of Norm) as kernel weights.
template <class NormImpl, class Out>
void stackOf(torch::nn::ModuleList linears, torch::nn::ModuleList norms, Out& out) {
  for (const auto& l : *linears) out.linears.push_back(denseOf(*l->as<torch::nn::LinearImpl>()));
  for (const auto& n : *norms) out.norms.push_back(normOf(*n->as<NormImpl>()));
}

kernels::ResidualStack residualOf(ResidualEncoderImpl& e) {
  kernels::ResidualStack out{denseOf(*e.input), {}, {}, e.gelu};
  for (const auto& l : *e.layers) out.layers.push_back(denseOf(*l->as<torch::nn::LinearImpl>()));
  for (const auto& n : *e.norms) out.norms.push_back(normOf(*n->as<torch::nn::LayerNormImpl>()));
  return out;
}

kernels::EncoderWeights encoderWeights(DheaEncoderImpl& e) {
  const NetworkConfig& c = e.c;
  kernels::EncoderWeights w;
  for (std::size_t i = 0; i < 4; ++i) {
    w.group_sizes[i] = c.group_sizes[i];
    w.tokens[i] = denseOf(*e.token_projections[i]->as<torch::nn::LinearImpl>());
  }
  w.token_dim = c.token_dim;
  w.heads = e.attention->heads;
  w.input = c.centered_input ? kernels::centeredInput : kernels::unitInput;  // chosen once
  w.dropout = c.dropout;
  w.space = residualOf(*e.space);
  w.barrier = residualOf(*e.barrier);
  stackOf<torch::nn::GroupNormImpl>(e.motion->linears, e.motion->norms, w.motion);
  stackOf<torch::nn::BatchNorm1dImpl>(e.noise->linears, e.noise->norms, w.noise);
  w.in_proj = denseOf(*e.attention->in_proj);
  w.out_proj = denseOf(*e.attention->out_proj);
  w.ffn1 = denseOf(*e.ffn1);
  w.ffn2 = denseOf(*e.ffn2);
  w.ffn3 = denseOf(*e.ffn3);
  w.ffn_norm = normOf(*e.ffn_norm);
  w.proj1 = denseOf(*e.proj1);
  w.proj2 = denseOf(*e.proj2);
  w.proj3 = denseOf(*e.proj3);
  w.proj_norm1 = normOf(*e.proj_norm1);
  w.proj_norm2 = normOf(*e.proj_norm2);
  w.parameters = e.parameters();
  return w;
}

}  // namespace

FlatEncoderImpl::FlatEncoderImpl(const NetworkConfig& c) {
  flat = register_module(
      "flat",
      torch::nn::Sequential(torch::nn::Linear(c.observationDim(), c.projection_width), torch::nn::ReLU(),
                            torch::nn::Linear(c.projection_width, c.projection_width), torch::nn::ReLU(),
                            torch::nn::Linear(c.projection_width, c.z_dim)));
}

torch::Tensor FlatEncoderImpl::forward(const torch::Tensor& s) {
  return flat->forward(s);
}

Encoder makeEncoder(const NetworkConfig& c) {
  if (c.flat_encoder) return std::make_shared<FlatEncoderImpl>(c);
  return std::make_shared<DheaEncoderImpl>(c);
}

DheaEncoderImpl::DheaEncoderImpl(const NetworkConfig& config) : c(config) {
  if (!c.input_order.empty()) {
    TORCH_CHECK(static_cast<int>(c.input_order.size()) == c.observationDim(),
                "Encoder: input_order must list every observation column");
    input_order = torch::tensor(c.input_order, torch::kInt64);
  }
  const int d = c.encoder_width;
  space = register_module("space", ResidualEncoder(c.group_sizes[0], d, c.encoder_layers, true));
  motion = register_module("motion", MotionEncoder(c.group_sizes[1], d, c.encoder_layers));
  barrier = register_module("barrier", ResidualEncoder(c.group_sizes[2], d, c.encoder_layers, false));
  noise = register_module("noise", NoiseEncoder(c.group_sizes[3], d, c.encoder_layers));
  token_projections = register_module("tokens", torch::nn::ModuleList());
  for (int i = 0; i < 4; ++i) token_projections->push_back(torch::nn::Linear(d, c.token_dim));
  attention = register_module("attention", SelfAttention(c.token_dim, c.heads));
  ffn1 = register_module("ffn1", torch::nn::Linear(c.token_dim, c.ffn_width));
  ffn2 = register_module("ffn2", torch::nn::Linear(c.ffn_width, c.ffn_width));
  ffn3 = register_module("ffn3", torch::nn::Linear(c.ffn_width, c.token_dim));
  ffn_norm = register_module("ffn_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({c.token_dim})));
  proj1 = register_module("proj1", torch::nn::Linear(4 * c.token_dim, c.projection_width));
  proj2 = register_module("proj2", torch::nn::Linear(c.projection_width, c.projection_width));
  proj3 = register_module("proj3", torch::nn::Linear(c.projection_width, c.z_dim));
  proj_norm1 =
      register_module("proj_norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({c.projection_width})));
  proj_norm2 =
      register_module("proj_norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({c.projection_width})));
  if (c.zero_bias_init) zeroLinearBiases(*this);
  kernel = encoderWeights(*this);
}

torch::Tensor DheaEncoderImpl::grouped(const torch::Tensor& s) const {
  return input_order.defined() ? s.index_select(1, input_order) : s;
}

torch::Tensor DheaEncoderImpl::forward(const torch::Tensor& s) {
  return fusedEncoderForward(kernel, grouped(s), is_training(), generator);
}

ActorImpl::ActorImpl(const NetworkConfig& c) : hidden(c.actor_hidden), tanh_output(c.tanh_actor) {
  gru = register_module(
      "gru", torch::nn::GRUCell(c.actor_reads_observation ? c.observationDim() : c.z_dim, c.actor_hidden));
  fc1 = register_module("fc1", torch::nn::Linear(c.actor_hidden, c.actor_hidden));
  fc2 = register_module("fc2", torch::nn::Linear(c.actor_hidden, c.actor_hidden));
  out = register_module("out", torch::nn::Linear(c.actor_hidden, c.action_params));
  kernel = {gru->weight_ih,
            gru->weight_hh,
            gru->bias_ih,
            gru->bias_hh,
            hidden,
            denseOf(*fc1),
            denseOf(*fc2),
            denseOf(*out),
            &actorBound(tanh_output),
            &actorGru(c.stored_state),
            parameters()};
}

torch::Tensor ActorImpl::forward(const torch::Tensor& z, const torch::Tensor& h_prev, torch::Tensor* h_out) {
  return fusedActorForward(kernel, z, h_prev, h_out);
}

namespace {
torch::Tensor uniformInit(const std::vector<int64_t>& shape, double fan_in) {
  const double bound = 1.0 / std::sqrt(fan_in);
  return torch::empty(shape).uniform_(-bound, bound);
}
}  // namespace

ExpertsImpl::ExpertsImpl(const NetworkConfig& config) : c(config) {
  const int64_t N = c.experts, H = c.expert_hidden, D = c.discrete_actions, in = c.z_dim + c.action_params;
  w_ih = register_parameter("w_ih", uniformInit({N, in, 3 * H}, static_cast<double>(H)));
  b_ih = register_parameter("b_ih", uniformInit({N, 3 * H}, static_cast<double>(H)));
  b_hh = register_parameter("b_hh", uniformInit({N, 3 * H}, static_cast<double>(H)));
  w1 = register_parameter("w1", uniformInit({N, H, H}, static_cast<double>(H)));
  b1 = register_parameter("b1", uniformInit({N, H}, static_cast<double>(H)));
  w2 = register_parameter("w2", uniformInit({N, H, D}, static_cast<double>(H)));
  b2 = register_parameter("b2", uniformInit({N, D}, static_cast<double>(H)));
  p_scale = register_parameter("p_scale", torch::ones({N, c.z_dim}));
  p_shift = register_parameter("p_shift", torch::zeros({N, c.z_dim}));
  p_w = register_parameter("p_w", uniformInit({N, c.z_dim, D}, static_cast<double>(c.z_dim)));
  bias = register_parameter("bias", torch::zeros({N, D}));
  gate_w = register_parameter("gate_w", uniformInit({c.z_dim, c.key_dim}, static_cast<double>(c.z_dim)));
  keys = register_parameter("keys", torch::randn({N, c.key_dim}));
  gate_b = register_parameter("gate_b", torch::zeros({N}));
  bias_mask = recurrentBiasMask(H);
  gate = makeGate(c);
  // Registered last, so that the zero-state networks draw the same initial values as before.
  if (c.stored_state) w_hh = register_parameter("w_hh", uniformInit({N, H, 3 * H}, static_cast<double>(H)));
  gru_ = &gruForm(c.stored_state);
  kernel = {c.z_dim,
            c.action_params,
            H,
            D,
            N,
            c.key_dim,
            c.top_k,
            gate->form(),
            &expertGru(c.stored_state),
            w_ih,
            b_ih,
            b_hh,
            w_hh,
            w1,
            b1,
            w2,
            b2,
            p_scale,
            p_shift,
            p_w,
            bias,
            gate_w,
            keys,
            gate_b,
            parameters()};
}

namespace {
/// An absent state is a zero one: the GRUs' h_{t-1}, or undefined.
torch::Tensor previous(const ExpertState* state) {
  return state ? state->in : torch::Tensor();
}

// The zero-state form: with h_{t-1} = 0 the reset and update gates' recurrent biases fold into the
// input gates (zeroStateGru); W_hh h = 0 is not computed and h_{t-1} is not read.
torch::Tensor foldedGateBias(const ExpertsImpl& e) {
  return foldRecurrentBias(e.b_ih, e.b_hh, e.bias_mask);
}
torch::Tensor fromZero(const ExpertsImpl& e, const torch::Tensor& gi, const torch::Tensor& /*h_prev*/) {
  const int64_t H = e.c.expert_hidden;
  return zeroStateGru(gi, e.b_hh.narrow(1, 2 * H, H).unsqueeze(1), H);
}
torch::Tensor noPassState(const torch::Tensor& /*h_in*/, int64_t /*passes*/) {
  return {};
}
torch::Tensor maskedQAutograd(ExpertsImpl& e, const torch::Tensor& z, const torch::Tensor& action,
                              torch::Tensor* alpha_out, const ExpertState* state) {
  const torch::Tensor alpha = e.weights(z);
  if (alpha_out) *alpha_out = alpha;
  return (alpha.t().unsqueeze(2) * e.maskedExpertValues(z, action, state)).sum(0);  // Eq. 29 per maneuver
}
torch::Tensor maskedQKernelUnlessRecorded(ExpertsImpl& e, const torch::Tensor& z, const torch::Tensor& action,
                                          torch::Tensor* alpha_out, const ExpertState* state) {
  if (torch::GradMode::is_enabled()) return maskedQAutograd(e, z, action, alpha_out, state);
  auto [q_final, alpha] = fusedMaskedQ(e.kernel, z, action);  // the target pass and acting
  if (alpha_out) *alpha_out = alpha;
  return q_final;
}

// The recurrent form (Eq. 28 from h_{t-1}): gh = W_hh h_{t-1} + b_hh beside the input gates' b_ih.
torch::Tensor inputGateBias(const ExpertsImpl& e) {
  return e.b_ih;
}
torch::Tensor fromPrevious(const ExpertsImpl& e, const torch::Tensor& gi, const torch::Tensor& h_prev) {
  return recurrentGru(gi, batchedMatmul(h_prev, e.w_hh, e.b_hh), h_prev, e.c.expert_hidden);
}
torch::Tensor everyPassFromPrevious(const torch::Tensor& h_in, int64_t passes) {
  // [N, B, H] -> [N, passes * B, H]: every maneuver's pass starts from the same h_{t-1}
  const int64_t N = h_in.size(0), B = h_in.size(1), H = h_in.size(2);
  return h_in.unsqueeze(1).expand({N, passes, B, H}).reshape({N, passes * B, H});
}

constexpr ExpertsImpl::GruForm kZeroStateForm{foldedGateBias, fromZero, noPassState,
                                              maskedQKernelUnlessRecorded},
    kRecurrentForm{inputGateBias, fromPrevious, everyPassFromPrevious, maskedQAutograd};
}  // namespace

const ExpertsImpl::GruForm& ExpertsImpl::gruForm(bool recurrent) {
  return recurrent ? kRecurrentForm : kZeroStateForm;
}

torch::Tensor ExpertsImpl::inputGates(const torch::Tensor& z) const {
  // W_ih [z; c] = W_ih,z z + W_ih,c c: the z part for every expert, [N, B, 3H], read from w_ih in place,
  // with the form's biases.
  return batchedMatmul(z, w_ih.narrow(1, 0, c.z_dim), gru_->gate_bias(*this));
}

torch::Tensor ExpertsImpl::gruState(const torch::Tensor& gi, const torch::Tensor& h_prev) const {
  // GRU_i of Eq. 28 from h_{t-1}, or from zero (W_hh h = 0, its biases remain). gi: [N, R, 3H].
  return gru_->state(*this, gi, h_prev);
}

torch::Tensor ExpertsImpl::firstLayer(const torch::Tensor& h) const {
  return torch::relu(batchedMatmul(h, w1, b1));
}

std::pair<torch::Tensor, torch::Tensor> ExpertsImpl::takenWithParameterGradient(const torch::Tensor& z,
                                                                                const torch::Tensor& action,
                                                                                const torch::Tensor& d) {
  // Row j sees only c_{j,d_j} (param_masking), so Q_final(z_j, d_j, .) is a function of one scalar and
  // its derivative is one forward-mode pass along the unit tangent e_{d_j}, written out: a fraction of
  // recording the pass for autograd and differentiating backwards (measured: the actor step of an
  // update 1.3 -> 0.6 ms). Hold rows (no parameter) get zero.
  TORCH_CHECK(!c.stored_state, "takenWithParameterGradient: zero-state GRUs only");
  return fusedTakenWithParameterGradient(kernel, z, action, d);
}

torch::Tensor ExpertsImpl::perceptionValues(const torch::Tensor& z) const {
  // P_i(z) = sum_j w_ij f_ij(z_j), f_ij(u) = tanh(a_ij u + b_ij) (Eq. 28's perception module), plus
  // the expert bias: [N, B, D].
  const torch::Tensor f =
      fastTanh(torch::addcmul(p_shift.unsqueeze(1), z.unsqueeze(0), p_scale.unsqueeze(1)));
  return batchedMatmul(f, p_w, bias);
}

torch::Tensor ExpertsImpl::expertValues(const torch::Tensor& z, const torch::Tensor& action,
                                        const ExpertState* state) {
  const torch::Tensor w_c = w_ih.narrow(1, c.z_dim, c.action_params);  // [N, |c|, 3H]
  const torch::Tensor gi = inputGates(z) + batchedMatmul(action, w_c);
  const torch::Tensor h = gruState(gi, previous(state));
  if (state && state->out) *state->out = h;
  const torch::Tensor mlp = batchedMatmul(firstLayer(h), w2, b2);  // [N, B, D]
  return mlp + perceptionValues(z);                                // Eq. 28
}

torch::Tensor ExpertsImpl::maskedExpertValues(const torch::Tensor& z, const torch::Tensor& action,
                                              const ExpertState* state) {
  // Pass d sees only c_d: its gates are the shared z part plus c_d times row d of W_ih,c (hold: none).
  // Only the GRU nonlinearity and the first MLP layer are evaluated per pass, and pass d keeps output
  // column d, so the passes cost far less than |D| full evaluations.
  const int64_t N = c.experts, B = z.size(0), D = c.discrete_actions, P = c.action_params,
                H = c.expert_hidden;
  // Row d of W_ih,c for pass d < |c|, a zero row for hold; c padded with a zero for hold to match.
  const torch::Tensor w_c = F::pad(w_ih.narrow(1, c.z_dim, P), F::PadFuncOptions({0, 0, 0, D - P}));
  const torch::Tensor c_pad = F::pad(action, F::PadFuncOptions({0, D - P}));  // [B, D]
  const torch::Tensor gi =  // [N, D, B, 3H] -> [N, D * B, 3H]
      torch::addcmul(inputGates(z).unsqueeze(1), c_pad.t().unsqueeze(0).unsqueeze(3), w_c.unsqueeze(2))
          .reshape({N, D * B, 3 * H});
  const torch::Tensor h = gruState(gi, gru_->per_pass(previous(state), D));
  if (state && state->out) *state->out = h.view({N, D, B, H});
  const torch::Tensor hidden = firstLayer(h).view({N * D, B, H});
  const torch::Tensor w2_d = w2.permute({0, 2, 1}).reshape({N * D, H, 1});  // column d for pass d
  const torch::Tensor mlp = batchedMatmul(hidden, w2_d).view({N, D, B}).permute({0, 2, 1}) + b2.unsqueeze(1);
  return mlp + perceptionValues(z);  // [N, B, D]
}

torch::Tensor PaperGate::scores(const torch::Tensor& z, const torch::Tensor& gate_w,
                                const torch::Tensor& keys, const torch::Tensor& gate_b) const {
  return torch::matmul(torch::matmul(z, gate_w), keys.t()) + gate_b;  // g_i = z^T W_g k_i + b_i
}

torch::Tensor NormalizedGate::scores(const torch::Tensor& z, const torch::Tensor& gate_w,
                                     const torch::Tensor& keys, const torch::Tensor& gate_b) const {
  const torch::Tensor zn = F::layer_norm(z, F::LayerNormFuncOptions({z_dim_}));
  return torch::matmul(torch::matmul(zn, gate_w), keys.t()) / std::sqrt(static_cast<double>(key_dim_)) +
         gate_b;
}

kernels::GateForm PaperGate::form() const {
  return {&gateInput(false), 1.0f};
}

kernels::GateForm NormalizedGate::form() const {
  return {&gateInput(true), static_cast<float>(1.0 / std::sqrt(static_cast<double>(key_dim_)))};
}

std::shared_ptr<const Gate> makeGate(const NetworkConfig& c) {
  if (c.normalized_gate) return std::make_shared<NormalizedGate>(c.z_dim, c.key_dim);
  return std::make_shared<PaperGate>();
}

torch::Tensor ExpertsImpl::scores(const torch::Tensor& z) {
  return gate->scores(z, gate_w, keys, gate_b);  // Eq. 26
}

torch::Tensor ExpertsImpl::weights(const torch::Tensor& z) {
  const torch::Tensor g = scores(z);
  const auto top = g.topk(c.top_k, 1);  // Omega_t
  const torch::Tensor masked = torch::full_like(g, -std::numeric_limits<float>::infinity())
                                   .scatter(1, std::get<1>(top), std::get<0>(top));
  return torch::softmax(masked,
                        1);  // Eq. 27: exactly zero outside Omega_t, so no gradient reaches those experts
}

bool ExpertsImpl::kernelCovers(const torch::Tensor& action, const ExpertState* state) {
  // The written-out pass gives no per-pass states (state->out) and no gradient to c.
  return !action.requires_grad() && (!state || !state->out);
}

torch::Tensor ExpertsImpl::forward(const torch::Tensor& z, const torch::Tensor& action,
                                   torch::Tensor* alpha_out, const ExpertState* state) {
  if (kernelCovers(action, state)) {
    auto [q_final, alpha] = fusedExpertsForward(kernel, z, action, {}, previous(state));
    if (alpha_out) *alpha_out = alpha;
    return q_final;
  }
  const torch::Tensor alpha = weights(z);                       // [B, N]
  const torch::Tensor q = expertValues(z, action, state);       // [N, B, D]
  torch::Tensor q_final = (alpha.t().unsqueeze(2) * q).sum(0);  // Eq. 29
  if (alpha_out) *alpha_out = alpha;
  return q_final;
}

torch::Tensor ExpertsImpl::takenQ(const torch::Tensor& z, const torch::Tensor& action, const torch::Tensor& d,
                                  torch::Tensor* alpha_out, const ExpertState* state) {
  if (kernelCovers(action, state)) {
    auto [q, alpha] = fusedExpertsForward(kernel, z, action, d, previous(state));
    if (alpha_out) *alpha_out = alpha;
    return q;
  }
  return forward(z, action, alpha_out, state).gather(1, d.unsqueeze(1)).squeeze(1);
}

torch::Tensor ExpertsImpl::nextState(const torch::Tensor& z, const torch::Tensor& action,
                                     const torch::Tensor& h_prev) {
  TORCH_CHECK(c.stored_state, "nextState: recurrent GRUs only");
  return fusedExpertStates(kernel, z, action, h_prev);
}

std::pair<torch::Tensor, torch::Tensor> ExpertsImpl::takenWithActionGradient(const torch::Tensor& z,
                                                                             const torch::Tensor& action,
                                                                             const torch::Tensor& d,
                                                                             const ExpertState& state) {
  return fusedTakenWithActionGradient(kernel, z, action, d, state.in);
}

torch::Tensor ExpertsImpl::maskedQ(const torch::Tensor& z, const torch::Tensor& action,
                                   torch::Tensor* alpha_out, const ExpertState* state) {
  // Zero-state: the written-out pass unless the pass is recorded; recurrent: the autograd form.
  return gru_->masked_q(*this, z, action, alpha_out, state);
}

}  // namespace auvlab::dhea
