#pragma once
// The DHEA-MECD networks (paper Sec. 5.1-5.2), in LibTorch. Equation numbers follow the paper's
// numbered equations in order (Eq. 12 is the space encoder, ..., Eq. 29 is Q_final).
//
//   encoder  (Sec. 5.1): four encoders -> four tokens -> 6-head self-attention -> feed-forward block
//                        -> flatten -> policy embedding z                      (Eq. 12-23)
//   actor    (Step 2):   GRU(z) -> 2-layer ReLU MLP -> tanh -> c in (-1, 1)^4  (Eq. 24-25)
//   experts  (Step 3-4): N experts, each GRU-MLP backbone + motion-stage-aware perception P_i,
//                        giving Q_i(z, d, c) for every d; computed batched, all N at once (Eq. 28)
//   gate:                g_i = z^T W_g k_i + b_i, Top-k, sparse softmax       (Eq. 26-27)
//   Q_final = sum_{i in Omega} alpha_i Q_i                                     (Eq. 29)
//
// Open choices (docs/dhea-mecd.md): the first layer of each encoder projects the sub-vector to the
// encoder width; P_i gives one value per discrete action (W_i^P tanh(a_i * z + b_i)).
// The GRUs are recurrent as Eq. 24 and 28 write them (h_t = GRU(x_t, h_{t-1}), `stored_state`), with
// the state kept in replay as R2D2's "stored state" (Kapturowski et al. 2019); or, the tuned default,
// zero-state: every step starts from h_{t-1} = 0, a gated transform of the input without W_hh.
// The gate score is Eq. 26 as written, or (the tuned default) on layer-normalized z scaled by
// 1/sqrt(key_dim) (`normalized_gate`).
//
// Model plus kernels: the classes here own the parameters (checkpoint names, initialization order)
// and pick each implementation once, at construction: the encoder through makeEncoder (DheaEncoderImpl
// or the flat ablation FlatEncoderImpl behind EncoderImpl), the gate's score through makeGate
// (NormalizedGate or PaperGate behind Gate). The passes run in the written-out kernels (fused_*.h,
// one autograd node each, every matrix product in oneDNN: learners/common/dnnl_gemm.h) on the plain
// weight structs of kernel_weights.h; the experts' autograd forms (expertValues, maskedExpertValues)
// remain for the passes no kernel covers: a gradient in c, or each maneuver's GRU state. The op-by-op
// reference of every kernel lives with the tests (tests/unit/dhea_reference.h).

#include <torch/torch.h>

#include <array>
#include <memory>
#include <vector>

#include "dropout_mask.h"
#include "kernel_weights.h"

namespace auvlab::dhea {

/// tanh(x) computed as 2 sigmoid(2x) - 1 (faster in this LibTorch build; same function).
torch::Tensor fastTanh(const torch::Tensor& x);
/// Inverted dropout (keep with probability 1 - p, scaled by 1 / (1 - p)); the identity when not
/// training. Draws one number from `generator` per call, so seeded runs and resumes stay exact.
/// Thread safety: as the generator (locked).
torch::Tensor fastDropout(const torch::Tensor& x, double p, bool training, at::Generator& generator);
/// [1 x 2H, 0 x H]: selects the reset and update gates' part of a GRU bias.
torch::Tensor recurrentBiasMask(int64_t hidden);
/// The gate biases of a zero-state GRU cell: b_ih + b_hh for the reset and update gates, b_ih for the
/// candidate. b_ih, b_hh: [..., 3H]; mask from recurrentBiasMask.
torch::Tensor foldRecurrentBias(const torch::Tensor& b_ih, const torch::Tensor& b_hh,
                                const torch::Tensor& mask);
/// A GRU cell's new state from a zero state (PyTorch's r, u, n order): gates = W_ih x + the folded
/// biases, [..., 3H]; b_hn = the candidate gate's recurrent bias. Returns [..., H]. Given the gates'
/// derivative along some direction (t_gates), also writes the state's (t_h): forward-mode.
torch::Tensor zeroStateGru(const torch::Tensor& gates, const torch::Tensor& b_hn, int64_t hidden,
                           const torch::Tensor* t_gates = nullptr, torch::Tensor* t_h = nullptr);
/// A GRU cell's step from h_prev (PyTorch's r, u, n order and formulas, as torch::nn::GRUCell):
/// gi = W_ih x + b_ih and gh = W_hh h_prev + b_hh, [..., 3H]; returns h = (1 - u) n + u h_prev.
torch::Tensor recurrentGru(const torch::Tensor& gi, const torch::Tensor& gh, const torch::Tensor& h_prev,
                           int64_t hidden);

struct NetworkConfig {
  std::array<int, 4> group_sizes{3, 2, 2, 2};  // |s_sp|, |s_mot|, |s_bar|, |s_noise| (encoder_grouping.h)
  // The observation's columns in the encoders' order, s_sp first (empty: the observation's own order).
  std::vector<int64_t> input_order;
  int encoder_width = 64;  // d (and m for the motion encoder)
  int encoder_layers = 2;
  int token_dim = 48;  // n, divisible by the 6 heads
  int heads = 6;
  int ffn_width = 96;
  double dropout = 0.1;
  int projection_width = 128;
  int z_dim = 64;
  int actor_hidden = 64;
  int experts = 5;  // N
  int top_k = 2;    // k
  int expert_hidden = 64;
  int key_dim = 16;
  int discrete_actions = 5;   // |D|
  int action_params = 4;      // |c|
  bool flat_encoder = false;  // ablation: a plain MLP on the flat observation, no encoders or attention
  // How the DHEA encoder (not the flat ablation) starts and what it reads; docs/dhea-mecd.md has the
  // measurements.
  // The paper gives no initialization: the linear layers' biases start at zero (as torch's
  // MultiheadAttention starts its projections), or at LibTorch's Linear default U(+-1/sqrt(fan_in)).
  bool zero_bias_init = true;
  // The encoders read s in [0, 1] as the environment gives it (Sec. 4), or 2 s - 1 (centered).
  bool centered_input = true;
  // Actor output: tanh (Eq. 25) or a linear output bounded by inverting gradients (Hausknecht and
  // Stone 2016) in the update; tanh saturated at +-1 for every state within a few thousand updates.
  bool tanh_actor = true;
  // Eq. 24 and 28 as written: recurrent GRUs, h_{t-1} given by the caller (else zero-state, no W_hh).
  bool stored_state = false;
  // Eq. 26 on layer-normalized z, divided by sqrt(key_dim) (the tuned default), or as written.
  bool normalized_gate = true;
  // The actor reads z (Eq. 24) or the observation s itself.
  bool actor_reads_observation = false;
  int observationDim() const { return group_sizes[0] + group_sizes[1] + group_sizes[2] + group_sizes[3]; }
};

/// Residual feed-forward encoder, h = LayerNorm(h + act(W h + b)): space (GELU, Eq. 12) and barrier
/// (ReLU, Eq. 14).
struct ResidualEncoderImpl : torch::nn::Module {
  ResidualEncoderImpl(int in, int width, int layers, bool gelu);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Linear input{nullptr};
  torch::nn::ModuleList layers, norms;
  bool gelu;
};
TORCH_MODULE(ResidualEncoder);

/// Motion encoder, h = GroupNorm(Swish(W h + b)) (Eq. 13).
struct MotionEncoderImpl : torch::nn::Module {
  MotionEncoderImpl(int in, int width, int layers);
  torch::Tensor forward(torch::Tensor x);
  torch::nn::ModuleList linears, norms;
};
TORCH_MODULE(MotionEncoder);

/// Noise encoder, h = BatchNorm(ReLU(W h + b)) (Eq. 15).
struct NoiseEncoderImpl : torch::nn::Module {
  NoiseEncoderImpl(int in, int width, int layers);
  torch::Tensor forward(torch::Tensor x);
  torch::nn::ModuleList linears, norms;
};
TORCH_MODULE(NoiseEncoder);

/// Multi-head self-attention over the token sequence (Eq. 18-20): Q = T W_Q, K = T W_K, V = T W_V with
/// the three projections in one matrix, per-head softmax(Q_h K_h^T / sqrt(d_h)) V_h, concatenation and
/// W_O. The same computation as torch::nn::MultiheadAttention without its generic checks and masks;
/// the per-head part is a custom autograd function over all rows at once (network.cpp, TokenAttention).
/// Input and output are [tokens, batch, n].
struct SelfAttentionImpl : torch::nn::Module {
  SelfAttentionImpl(int dim, int heads);
  torch::Tensor forward(const torch::Tensor& T);
  torch::nn::Linear in_proj{nullptr}, out_proj{nullptr};
  int dim, heads;
};
TORCH_MODULE(SelfAttention);

/// Observation -> policy embedding z: the interface of the encoder variants (makeEncoder).
struct EncoderImpl : torch::nn::Module {
  /// z, [batch, z_dim], for s [batch, S] in the observation's column order.
  virtual torch::Tensor forward(const torch::Tensor& s) = 0;
  // Dropout's random stream: torch's default generator unless the owner hands it its own.
  at::Generator generator = at::detail::getDefaultCPUGenerator();
};
using Encoder = std::shared_ptr<EncoderImpl>;

/// The information extraction framework of Sec. 5.1 (Eq. 12-23), its pass the written-out kernel
/// (fused_encoder.h).
struct DheaEncoderImpl final : EncoderImpl {
  explicit DheaEncoderImpl(const NetworkConfig& c);
  torch::Tensor forward(const torch::Tensor& s) override;
  /// s with its columns in the encoders' order (NetworkConfig::input_order): [s_sp; s_mot; s_bar; s_noise].
  torch::Tensor grouped(const torch::Tensor& s) const;
  NetworkConfig c;
  torch::Tensor input_order;  // c.input_order as an index tensor (undefined when empty)
  ResidualEncoder space{nullptr}, barrier{nullptr};
  MotionEncoder motion{nullptr};
  NoiseEncoder noise{nullptr};
  torch::nn::ModuleList token_projections;                        // t_i = W_i h_i + b_i (Eq. 16)
  SelfAttention attention{nullptr};                               // Eq. 18-20
  torch::nn::Linear ffn1{nullptr}, ffn2{nullptr}, ffn3{nullptr};  // Eq. 21
  torch::nn::LayerNorm ffn_norm{nullptr};
  torch::nn::Linear proj1{nullptr}, proj2{nullptr}, proj3{nullptr};  // Eq. 22-23
  torch::nn::LayerNorm proj_norm1{nullptr}, proj_norm2{nullptr};
  /// The weights as the written-out kernel reads them (kernel_weights.h), listed once at construction
  /// (with parameters(), for the gradient anchor: listing them per call took 2.7% of an update).
  kernels::EncoderWeights kernel;
};
TORCH_MODULE(DheaEncoder);

/// The flat ablation (`encoder: flat`): a plain MLP on the flat observation, no encoders or attention.
struct FlatEncoderImpl final : EncoderImpl {
  explicit FlatEncoderImpl(const NetworkConfig& c);
  torch::Tensor forward(const torch::Tensor& s) override;
  torch::nn::Sequential flat{nullptr};
};

/// The encoder NetworkConfig::flat_encoder names, built from torch's default generator.
Encoder makeEncoder(const NetworkConfig& c);

/// The continuous action network (Eq. 24-25), its pass the written-out kernel (fused_actor.h). With
/// h_prev [B, H] the GRU steps from it (Eq. 24) and `h_out` receives h_t (a pass that records nothing
/// only); without, it starts from zero. x and h_prev get no gradient.
struct ActorImpl : torch::nn::Module {
  explicit ActorImpl(const NetworkConfig& c);
  torch::Tensor forward(const torch::Tensor& z, const torch::Tensor& h_prev = {},
                        torch::Tensor* h_out = nullptr);
  torch::nn::GRUCell gru{nullptr};
  torch::nn::Linear fc1{nullptr}, fc2{nullptr}, out{nullptr};
  int hidden;
  bool tanh_output;
  /// The weights as the written-out kernels read them (kernel_weights.h), listed once at construction
  /// (with parameters(), for the gradient anchor: listing them per call took 2.7% of an update).
  kernels::ActorWeights kernel;
};
TORCH_MODULE(Actor);

/// The experts' GRU states (stored-state mode): `in` is h_{t-1}, [N, batch, H]; `out`, when set,
/// receives h_t: [N, batch, H] from the unmasked pass, [N, |D|, batch, H] (one per maneuver's pass)
/// from the masked one. Without a state the GRUs start from zero.
struct ExpertState {
  torch::Tensor in;
  torch::Tensor* out = nullptr;
};

/// The gate's score (Eq. 26), a strategy chosen once by makeGate: g [batch, N] from z and the gate's
/// parameters W_g [z, key], k_i [N, key], b_i [N], and its form as the experts' kernel reads it.
/// Thread safety: immutable.
class Gate {
 public:
  virtual ~Gate() = default;
  virtual torch::Tensor scores(const torch::Tensor& z, const torch::Tensor& gate_w, const torch::Tensor& keys,
                               const torch::Tensor& gate_b) const = 0;
  virtual kernels::GateForm form() const = 0;
};

/// Eq. 26 as written: g_i = z^T W_g k_i + b_i (`gate_score: paper`).
class PaperGate final : public Gate {
 public:
  torch::Tensor scores(const torch::Tensor& z, const torch::Tensor& gate_w, const torch::Tensor& keys,
                       const torch::Tensor& gate_b) const override;
  kernels::GateForm form() const override;
};

/// The tuned default (`gate_score: normalized`): Eq. 26 on z layer-normalized (no affine parameters),
/// the product scaled by 1/sqrt(key_dim). Unscaled scores grew with z until the sparse softmax
/// saturated at (1, 0) and one expert took every step (router collapse, measured: gate entropy 1e-22
/// after 40 episodes).
class NormalizedGate final : public Gate {
 public:
  NormalizedGate(int z_dim, int key_dim) : z_dim_(z_dim), key_dim_(key_dim) {}
  torch::Tensor scores(const torch::Tensor& z, const torch::Tensor& gate_w, const torch::Tensor& keys,
                       const torch::Tensor& gate_b) const override;
  kernels::GateForm form() const override;

 private:
  int z_dim_, key_dim_;
};

/// The gate NetworkConfig::normalized_gate names.
std::shared_ptr<const Gate> makeGate(const NetworkConfig& c);

/// Gating and experts: Q_i for all N experts in one batched pass, and Q_final (Eq. 26-29). The passes
/// run in the written-out kernels (fused_experts.h) except where only autograd gives what is asked (a
/// gradient in c, each maneuver's GRU state, a recorded masked pass): there the autograd form
/// (expertValues, maskedExpertValues and their pieces) runs.
struct ExpertsImpl : torch::nn::Module {
  explicit ExpertsImpl(const NetworkConfig& c);
  /// Q_i(z, d, c) for every expert and discrete action: [N, batch, |D|] (autograd form).
  torch::Tensor expertValues(const torch::Tensor& z, const torch::Tensor& c,
                             const ExpertState* state = nullptr);
  /// The same with maneuver d's column computed from c_d alone (the others zeroed): [N, batch, |D|]
  /// (autograd form).
  torch::Tensor maskedExpertValues(const torch::Tensor& z, const torch::Tensor& c,
                                   const ExpertState* state = nullptr);
  /// Gate scores g (Eq. 26): [batch, N].
  torch::Tensor scores(const torch::Tensor& z);
  /// Sparse softmax weights alpha over the Top-k set (Eq. 27): [batch, N], zero outside Omega.
  torch::Tensor weights(const torch::Tensor& z);
  /// Q_final(z, d, c) for every d (Eq. 29): [batch, |D|]; `alpha_out` receives the weights.
  torch::Tensor forward(const torch::Tensor& z, const torch::Tensor& c, torch::Tensor* alpha_out = nullptr,
                        const ExpertState* state = nullptr);
  /// Q_final(z_j, d_j, c_j) for the taken maneuvers d [B]: forward's column d_j per row, [B] (the
  /// update's critic pass, with c masked by the caller for param_masking).
  torch::Tensor takenQ(const torch::Tensor& z, const torch::Tensor& c, const torch::Tensor& d,
                       torch::Tensor* alpha_out = nullptr, const ExpertState* state = nullptr);
  /// Q_final(z, d, c) for every d with maneuver d seeing only its own parameter c_d (the others zeroed):
  /// the multi-pass idea of MP-DQN (Bester et al. 2019), as one batch of |D| * batch rows. [batch, |D|].
  torch::Tensor maskedQ(const torch::Tensor& z, const torch::Tensor& c, torch::Tensor* alpha_out = nullptr,
                        const ExpertState* state = nullptr);
  /// Q_final(z_j, d_j, c_j) with row j seeing only c_{j,d_j} (as maskParameters), and dQ/dc: [B] and
  /// [B, |c|] (zero except column d_j). Computed without autograd, by forward-mode differentiation
  /// written out (fused_experts.h). Zero-state GRUs only.
  std::pair<torch::Tensor, torch::Tensor> takenWithParameterGradient(const torch::Tensor& z,
                                                                     const torch::Tensor& c,
                                                                     const torch::Tensor& d);
  /// Q_final(z_j, d_j, c_j) over the whole c from the recurrent state h_{t-1} (stored_state), [B], and
  /// dQ/dc, [B, |c|]: the actor's step without masking. Written out in reverse mode (fused_experts.h).
  /// No parameter gets a gradient.
  std::pair<torch::Tensor, torch::Tensor> takenWithActionGradient(const torch::Tensor& z,
                                                                  const torch::Tensor& c,
                                                                  const torch::Tensor& d,
                                                                  const ExpertState& state);
  /// Every expert's h_t [N, B, H] from h_{t-1} [N, B, H] for the action c taken (stored_state; all
  /// experts advance, selected or not): expertValues' state, written out, without autograd.
  torch::Tensor nextState(const torch::Tensor& z, const torch::Tensor& c, const torch::Tensor& h_prev);
  NetworkConfig c;
  // Batched GRU cell per expert (zero initial state): input weights [N, in, 3H], biases [N, 3H].
  torch::Tensor w_ih, b_ih, b_hh;
  torch::Tensor w_hh;                   // [N, H, 3H], stored-state mode only
  torch::Tensor w1, b1, w2, b2;         // MLP_i: [N, H, H], [N, H], [N, H, |D|], [N, |D|]
  torch::Tensor p_scale, p_shift, p_w;  // P_i: tanh(a_i * z + b_i) -> W_i^P [N, z, |D|]
  torch::Tensor bias;                   // b_i^E [N, |D|]
  torch::Tensor gate_w, keys, gate_b;   // W_g [z, key], k_i [N, key], b_i [N]
  torch::Tensor bias_mask;              // recurrentBiasMask, a constant (not a parameter or buffer)
  std::shared_ptr<const Gate> gate;     // Eq. 26's form (makeGate)
  /// The weights as the written-out kernels read them (kernel_weights.h), listed once at construction
  /// (with parameters(), for the gradient anchor: listing them per call took 2.7% of an update).
  kernels::ExpertWeights kernel;

  // ---- the autograd form's pieces ----
  /// W_ih,z z + the gates' biases for every expert, [N, B, 3H] (zero-state: the recurrent biases of
  /// the reset and update gates folded in).
  torch::Tensor inputGates(const torch::Tensor& z) const;
  /// The GRU state h_t from the input gates [N, R, 3H] and h_{t-1} [N, R, H] (undefined: zero).
  torch::Tensor gruState(const torch::Tensor& gi, const torch::Tensor& h_prev) const;
  /// The first MLP layer on h_t: relu(W_1 h + b_1).
  torch::Tensor firstLayer(const torch::Tensor& h) const;
  /// P_i(z) plus the expert bias, [N, B, |D|].
  torch::Tensor perceptionValues(const torch::Tensor& z) const;

  /// The GRU's form (zero-state or recurrent, by c.stored_state), picked once at construction: the
  /// input gates' biases, h_t from the gates and h_{t-1}, h_{t-1} for every maneuver's pass
  /// [N, passes * B, H] (zero-state: none), and maskedQ's pass.
  struct GruForm {
    torch::Tensor (*gate_bias)(const ExpertsImpl& e);
    torch::Tensor (*state)(const ExpertsImpl& e, const torch::Tensor& gi, const torch::Tensor& h_prev);
    torch::Tensor (*per_pass)(const torch::Tensor& h_in, int64_t passes);
    torch::Tensor (*masked_q)(ExpertsImpl& e, const torch::Tensor& z, const torch::Tensor& c,
                              torch::Tensor* alpha_out, const ExpertState* state);
  };

 private:
  static const GruForm& gruForm(bool recurrent);
  const GruForm* gru_ = nullptr;
  /// Whether the written-out pass (fused_experts.h) gives what forward and takenQ are asked for.
  static bool kernelCovers(const torch::Tensor& action, const ExpertState* state);
};
TORCH_MODULE(Experts);

}  // namespace auvlab::dhea
