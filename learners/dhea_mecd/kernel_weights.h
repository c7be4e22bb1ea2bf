#pragma once
// The DHEA networks' weights as the written-out kernels read them (fused_encoder.h, fused_experts.h,
// fused_actor.h): plain structs of tensor handles and sizes, no modules. The model (network.h) fills
// them once, at construction; the handles stay valid for the model's life, because FlatParameters
// (set_data) and loading (set_) change a parameter's storage in place. A kernel reads the weights
// through them and writes gradients to the same tensors' .grad (kernel_support.h: Gradients).
//
// Thread safety: a value type; the kernels only read the tensors, except the noise encoder's
// BatchNorm statistics, which a training pass updates.

#include <torch/torch.h>

#include <array>
#include <cstdint>
#include <vector>

namespace auvlab::dhea::kernels {

/// A dense layer in torch's layout: y = x W^T + b, W [out, in], b [out].
struct Dense {
  torch::Tensor weight, bias;
};

/// A normalization over groups of each row (LayerNorm: one group; GroupNorm: `groups`), with its
/// affine parameters [C].
struct RowNorm {
  torch::Tensor weight, bias;
  int64_t groups = 1;
  double eps = 1e-5;
};

/// BatchNorm1d over the rows: affine parameters, running statistics (updated by a training pass, as
/// LibTorch does) and the batch count.
struct BatchNorm {
  torch::Tensor weight, bias, running_mean, running_var, batches_tracked;
  double eps = 1e-5, momentum = 0.1;
};

/// Space (GELU) and barrier (ReLU) encoders: h = LayerNorm(h + act(W h + b)) after the input layer.
struct ResidualStack {
  Dense input;
  std::vector<Dense> layers;
  std::vector<RowNorm> norms;
  bool gelu = true;
};

/// Motion (GroupNorm(Swish(W h + b))) and noise (BatchNorm(ReLU(W h + b))) encoders.
template <class Norm>
struct NormStack {
  std::vector<Dense> linears;
  std::vector<Norm> norms;
};

/// What the encoders read of s [B, S] (contiguous): 2 s - 1 (centered) or s as the environment gives it
/// (`encoder_input`), picked once, when the model lists its weights.
using EncoderInput = torch::Tensor (*)(const torch::Tensor& s);
inline torch::Tensor centeredInput(const torch::Tensor& s) {
  // One loop rather than two ops (s * 2.0 - 1.0 rounds the same: the doubling is exact).
  const torch::Tensor x = s.to(torch::kFloat32).contiguous();
  torch::Tensor y = torch::empty(x.sizes());
  const float* in = x.data_ptr<float>();
  float* out = y.data_ptr<float>();
  for (int64_t i = 0; i < x.numel(); ++i) out[i] = in[i] * 2.0f - 1.0f;
  return y;
}
inline torch::Tensor unitInput(const torch::Tensor& s) {
  return s.contiguous();
}

/// The DHEA encoder (Sec. 5.1, Eq. 12-23).
struct EncoderWeights {
  std::array<int64_t, 4> group_sizes{};  // |s_sp|, |s_mot|, |s_bar|, |s_noise|
  int64_t token_dim = 0, heads = 0;
  EncoderInput input = centeredInput;
  double dropout = 0.0;
  ResidualStack space, barrier;
  NormStack<RowNorm> motion;
  NormStack<BatchNorm> noise;
  std::array<Dense, 4> tokens;  // t_i = W_i h_i + b_i (Eq. 16)
  Dense in_proj, out_proj;      // Eq. 18, 20
  Dense ffn1, ffn2, ffn3;       // Eq. 21
  RowNorm ffn_norm;
  Dense proj1, proj2, proj3;  // Eq. 22-23
  RowNorm proj_norm1, proj_norm2;
  std::vector<torch::Tensor> parameters;  // every parameter, for the gradient anchor
};

/// What the gate scores of z, with its backward (fused_experts.h: gateInput): z, or z layer-normalized
/// without affine parameters.
struct GateInput;

/// How the gate scores z (Eq. 26): its input and the product scaled by `scale`, picked once (network.h:
/// the Gate strategies give both forms).
struct GateForm {
  const GateInput* input = nullptr;
  float scale = 1.0f;
};

/// The experts' GRU passes, zero-state or recurrent (fused_experts.h: expertGru), picked once.
struct ExpertGruForm;

/// The gate and the experts (Sec. 5.2, Eq. 26-29), batched over the N experts. Recurrent GRUs when
/// w_hh is defined (Eq. 28 from h_{t-1}), else zero-state ones; `gru` is that form's passes.
struct ExpertWeights {
  int64_t z_dim = 0, action_params = 0, expert_hidden = 0, discrete_actions = 0, experts = 0, key_dim = 0,
          top_k = 0;
  GateForm gate;
  const ExpertGruForm* gru = nullptr;
  torch::Tensor w_ih, b_ih, b_hh, w_hh;  // [N, in, 3H], [N, 3H], [N, 3H], [N, H, 3H]
  torch::Tensor w1, b1, w2, b2;          // MLP_i: [N, H, H], [N, H], [N, H, |D|], [N, |D|]
  torch::Tensor p_scale, p_shift, p_w;   // P_i: tanh(a_i * z + b_i) -> W_i^P [N, z, |D|]
  torch::Tensor bias;                    // b_i^E [N, |D|]
  torch::Tensor gate_w, keys, gate_b;    // W_g [z, key], k_i [N, key], b_i [N]
  std::vector<torch::Tensor> parameters;
  bool recurrent() const { return w_hh.defined(); }
};

/// How the actor's output is bounded (`actor_output`), picked once, when the model lists its weights
/// (fused_actor.h: actorBound): `forward` bounds c in place (Eq. 25's tanh, or nothing: inverting
/// gradients bound it in the update), `backward` turns dL/dc into dL/d(pre-activation) in place.
struct ActorBound {
  void (*forward)(torch::Tensor& c);
  void (*backward)(torch::Tensor& dc, const torch::Tensor& c);
};

/// The actor GRU's passes, zero-state or recurrent (fused_actor.h: actorGru), picked once.
struct ActorGruForm;

/// The continuous action network (Eq. 24-25): a GRU cell in torch::nn::GRUCell's layout, stepping as
/// `gru` says, then two ReLU layers and the output, bounded as `bound` says.
struct ActorWeights {
  torch::Tensor w_ih, w_hh, b_ih, b_hh;  // [3H, in], [3H, H], [3H], [3H]
  int64_t hidden = 0;
  Dense fc1, fc2, out;
  const ActorBound* bound = nullptr;
  const ActorGruForm* gru = nullptr;
  std::vector<torch::Tensor> parameters;
};

}  // namespace auvlab::dhea::kernels
