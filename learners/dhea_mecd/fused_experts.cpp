#include "fused_experts.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <vector>

#include "dnnl_gemm.h"
#include "kernel_support.h"
#include "recurrent_gru_kernel.h"
#include "vector_clones.h"
#include "zero_state_gru_kernel.h"

namespace auvlab::dhea {
namespace {
using namespace kernels;  // data, Gradients, and the torch names below

constexpr double kGateNormEps =
    1e-5;  // F::layer_norm's default, as the gate's autograd form uses it (network.h: NormalizedGate)

/// The sizes of one pass.
struct Dims {
  int64_t B, Z, P, H, D, N, key, top_k;
  Dims(const ExpertWeights& e, int64_t batch)
      : B(batch),
        Z(e.z_dim),
        P(e.action_params),
        H(e.expert_hidden),
        D(e.discrete_actions),
        N(e.experts),
        key(e.key_dim),
        top_k(e.top_k) {}
};

/// Expert i's slice of a parameter [N, ...] (or of its gradient).
const float* of(const Tensor& param, int64_t i) {
  return data(param) + i * (param.numel() / param.size(0));
}
float* of(float* grad, const Tensor& param, int64_t i) {
  return grad + i * (param.numel() / param.size(0));
}

/// Which expert sees which row. Slots are expert-major: expert i's are [offset[i], offset[i + 1]),
/// its batch rows in ascending order; slot t is batch row row[t] seen by expert expert[t]. A pass
/// may give each slot several consecutive rows of its buffers (`per_slot`: one per maneuver).
struct Routing {
  std::vector<int64_t> row, expert, offset;
  int64_t slots() const { return static_cast<int64_t>(row.size()); }
  /// Calls f(i, first buffer row, rows) for every expert that sees a row.
  template <typename F>
  void forEachBlock(int64_t per_slot, F&& f) const {
    for (std::size_t i = 0; i + 1 < offset.size(); ++i)
      if (offset[i + 1] > offset[i])
        f(static_cast<int64_t>(i), offset[i] * per_slot, (offset[i + 1] - offset[i]) * per_slot);
  }
};

float dot(const float* a, const float* b, int64_t n, int64_t b_stride = 1) {
  float sum = 0.0f;
  for (int64_t j = 0; j < n; ++j) sum += a[j] * b[j * b_stride];
  return sum;
}

/// tanh(x) in place as 2 sigmoid(2x) - 1 over a buffer that holds 2x (fastTanh's form).
AUVLAB_VECTOR_CLONES void tanhFromDoubled(Tensor& doubled) {
  doubled.sigmoid_();
  float* v = data(doubled);
  for (int64_t k = 0; k < doubled.numel(); ++k) v[k] = 2.0f * v[k] - 1.0f;
}

// ---- the gate (Eq. 26-27) ----

/// alpha [B, N], zero outside each row's Top-k set, and the routing it implies; the gate's input
/// (layer-normalized z, or z) and zn W_g for the backward pass.
struct Gate {
  Tensor alpha, zn, rstd, zw;
  Routing routing;
};

/// The gate's input z itself (Eq. 26 as written).
void rawInput(const Dims& /*s*/, const Tensor& z, Gate& g) {
  g.zn = z;
}
/// The gate's input z layer-normalized without affine parameters (the tuned default), with 1/std per row.
void normalizedInput(const Dims& s, const Tensor& z, Gate& g) {
  g.zn = torch::empty({s.B, s.Z});
  g.rstd = torch::empty({s.B});
  const float* __restrict Zp = data(z);
  float* __restrict X = data(g.zn), * __restrict R = data(g.rstd);
  for (int64_t b = 0; b < s.B; ++b) {
    const float* zb = Zp + b * s.Z;
    float mean = 0.0f, var = 0.0f;
    for (int64_t j = 0; j < s.Z; ++j) mean += zb[j];
    mean /= static_cast<float>(s.Z);
    for (int64_t j = 0; j < s.Z; ++j) var += (zb[j] - mean) * (zb[j] - mean);
    R[b] = 1.0f / std::sqrt(var / static_cast<float>(s.Z) + static_cast<float>(kGateNormEps));
    for (int64_t j = 0; j < s.Z; ++j) X[b * s.Z + j] = (zb[j] - mean) * R[b];
  }
}

/// dL/dz from d_zw = dL/d(zn W_g), added to dz: through W_g (the raw input), and through the layer norm.
void rawInputBackward(const ExpertWeights& e, const Dims& s, const Gate& /*g*/, const Tensor& d_zw,
                      float* dz) {
  learning::sgemm(false, true, s.B, s.Z, s.key, data(d_zw), s.key, data(e.gate_w), s.key, 1.0f, dz, s.Z);
}
void normalizedInputBackward(const ExpertWeights& e, const Dims& s, const Gate& g, const Tensor& d_zw,
                             float* dz) {
  Tensor d_zn = torch::empty({s.B, s.Z});
  const float *dX = data(d_zn), *X = data(g.zn), *R = data(g.rstd);
  learning::sgemm(false, true, s.B, s.Z, s.key, data(d_zw), s.key, data(e.gate_w), s.key, 0.0f, data(d_zn),
                  s.Z);
  for (int64_t b = 0; b < s.B; ++b) {  // layer norm without affine parameters
    const float *dx = dX + b * s.Z, *x = X + b * s.Z;
    float mean_d = 0.0f;
    for (int64_t j = 0; j < s.Z; ++j) mean_d += dx[j];
    mean_d /= static_cast<float>(s.Z);
    const float mean_dx = dot(dx, x, s.Z) / static_cast<float>(s.Z);
    for (int64_t j = 0; j < s.Z; ++j) dz[b * s.Z + j] += R[b] * (dx[j] - mean_d - x[j] * mean_dx);
  }
}

}  // namespace
}  // namespace auvlab::dhea

namespace auvlab::dhea::kernels {
/// The gate's input, picked once (gateInput): z's form the scores read, into the gate's record, and its
/// backward.
struct GateInput {
  void (*forward)(const Dims& s, const Tensor& z, Gate& g);
  void (*backward)(const ExpertWeights& e, const Dims& s, const Gate& g, const Tensor& d_zw, float* dz);
};
}  // namespace auvlab::dhea::kernels

namespace auvlab::dhea {
namespace {
constexpr kernels::GateInput kRawGateInput{rawInput, rawInputBackward},
    kNormalizedGateInput{normalizedInput, normalizedInputBackward};
}  // namespace

const kernels::GateInput& gateInput(bool normalized) {
  return normalized ? kNormalizedGateInput : kRawGateInput;
}

namespace {
float gateScale(const ExpertWeights& e) {
  return e.gate.scale;
}

/// Top-k of each row's scores and the sparse softmax over them; the routing lists each expert's rows.
void route(const Dims& s, const float* scores, Gate& g) {
  g.alpha = torch::zeros({s.B, s.N});
  float* A = data(g.alpha);
  std::vector<std::vector<int64_t>> rows(static_cast<std::size_t>(s.N));
  std::vector<int64_t> order(static_cast<std::size_t>(s.N));
  for (int64_t b = 0; b < s.B; ++b) {
    const float* sc = scores + b * s.N;
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + s.top_k, order.end(),
                      [&](int64_t i, int64_t j) { return sc[i] > sc[j] || (sc[i] == sc[j] && i < j); });
    float sum = 0.0f;
    for (int64_t m = 0; m < s.top_k; ++m)
      sum += A[b * s.N + order[m]] = std::exp(sc[order[m]] - sc[order[0]]);
    for (int64_t m = 0; m < s.top_k; ++m) {
      A[b * s.N + order[m]] /= sum;
      rows[static_cast<std::size_t>(order[m])].push_back(b);
    }
  }
  Routing& r = g.routing;
  r.offset.push_back(0);
  for (int64_t i = 0; i < s.N; ++i) {
    for (const int64_t b : rows[static_cast<std::size_t>(i)]) {
      r.row.push_back(b);
      r.expert.push_back(i);
    }
    r.offset.push_back(r.slots());
  }
}

Gate gateForward(const ExpertWeights& e, const Dims& s, const Tensor& z) {
  Gate g;
  e.gate.input->forward(s, z, g);
  g.zw = torch::empty({s.B, s.key});
  learning::sgemm(false, false, s.B, s.key, s.Z, data(g.zn), s.Z, data(e.gate_w), s.key, 0.0f, data(g.zw),
                  s.key);
  Tensor scores = torch::empty({s.B, s.N});
  float* S = data(scores);
  learning::sgemm(false, true, s.B, s.N, s.key, data(g.zw), s.key, data(e.keys), s.key, 0.0f, S, s.N);
  const float scale = gateScale(e), *gb = data(e.gate_b);
  for (int64_t b = 0; b < s.B; ++b)
    for (int64_t i = 0; i < s.N; ++i) S[b * s.N + i] = S[b * s.N + i] * scale + gb[i];
  route(s, S, g);
  return g;
}

/// The backward of gateForward from dL/dalpha [B, N]: adds dL/dz to dz, writes the gate's gradients.
void gateBackward(const ExpertWeights& e, const Dims& s, const Gate& g, const float* dA, float* dz,
                  Gradients& grads) {
  Tensor d_scores = torch::empty({s.B, s.N});
  const float *A = data(g.alpha), scale = gateScale(e);
  float *dS = data(d_scores), *d_gate_b = grads.of(e.gate_b);
  for (int64_t b = 0; b < s.B; ++b) {  // the softmax over the Top-k set; zero outside it (alpha = 0)
    const float weighted = dot(A + b * s.N, dA + b * s.N, s.N);
    for (int64_t i = 0; i < s.N; ++i) {
      const float dg = A[b * s.N + i] * (dA[b * s.N + i] - weighted);
      d_gate_b[i] += dg;
      dS[b * s.N + i] = dg * scale;
    }
  }
  Tensor d_zw = torch::empty({s.B, s.key});
  learning::sgemm(false, false, s.B, s.key, s.N, dS, s.N, data(e.keys), s.key, 0.0f, data(d_zw), s.key);
  learning::sgemm(true, false, s.N, s.key, s.B, dS, s.N, data(g.zw), s.key, 1.0f, grads.of(e.keys), s.key);
  learning::sgemm(true, false, s.Z, s.key, s.B, data(g.zn), s.Z, data(d_zw), s.key, 1.0f, grads.of(e.gate_w),
                  s.key);
  e.gate.input->backward(e, s, g, d_zw, dz);
}

// ---- the experts (Eq. 28), over the slots of a routing ----

/// Each slot's rows of x (z, or [z; c] when c is given): [T, |z|] or [T, |z| + |c|].
Tensor gatherInputs(const Dims& s, const Routing& r, const Tensor& z, const Tensor* c) {
  const int64_t width = c ? s.Z + s.P : s.Z;
  Tensor x = torch::empty({r.slots(), width});
  float* X = data(x);
  for (int64_t t = 0; t < r.slots(); ++t) {
    std::memcpy(X + t * width, data(z) + r.row[t] * s.Z, sizeof(float) * static_cast<std::size_t>(s.Z));
    if (c)
      std::memcpy(X + t * width + s.Z, data(*c) + r.row[t] * s.P,
                  sizeof(float) * static_cast<std::size_t>(s.P));
  }
  return x;
}

/// The input gates W_ih x + the folded biases of each slot (zero-state: b_ih + b_hh for r and u,
/// b_ih for n), [T, 3H], for x [T, K] read against the first K rows of W_ih.
Tensor inputGates(const ExpertWeights& e, const Dims& s, const Routing& r, const Tensor& x) {
  const int64_t K = x.size(1), G = 3 * s.H;
  Tensor gi = torch::empty({r.slots(), G});
  std::vector<float> fold(static_cast<std::size_t>(G));
  r.forEachBlock(1, [&](int64_t i, int64_t first, int64_t rows) {
    kernels::foldGateBias(of(e.b_ih, i), of(e.b_hh, i), s.H, fold.data());
    learning::fillRows(data(gi) + first * G, rows, G, fold.data());
    learning::sgemm(false, false, rows, G, K, data(x) + first * K, K, of(e.w_ih, i), G, 1.0f,
                    data(gi) + first * G, G);
  });
  return gi;
}

/// Expert i's GRU cell as the recurrent kernel reads it: the first `input` rows of W_ih, [input, 3H].
kernels::GruWeights expertGru(const ExpertWeights& e, int64_t i, int64_t input) {
  return {of(e.w_ih, i), of(e.w_hh, i), of(e.b_ih, i), of(e.b_hh, i), input, e.expert_hidden, true};
}

/// Each slot's h_{t-1}: row row[t] of expert expert[t]'s state h_in [N, B, H]; [T, H].
Tensor gatherStates(const Dims& s, const Routing& r, const Tensor& h_in) {
  Tensor hp = torch::empty({r.slots(), s.H});
  for (int64_t t = 0; t < r.slots(); ++t)
    std::memcpy(data(hp) + t * s.H, data(h_in) + (r.expert[t] * s.B + r.row[t]) * s.H,
                sizeof(float) * static_cast<std::size_t>(s.H));
  return hp;
}

/// The experts' recurrent GRU from h_{t-1} (Eq. 28, stored state) over the slots of x [T, K] and hp
/// [T, H]: both gates' products per expert block, the cell once over all; gh receives the recurrent gates.
kernels::RecurrentGruRows recurrentRows(const ExpertWeights& e, const Dims& s, const Routing& r,
                                        const Tensor& x, const Tensor& hp, Tensor& gh) {
  const int64_t K = x.size(1), G = 3 * s.H;
  const Tensor gi = torch::empty({r.slots(), G});
  gh = torch::empty({r.slots(), G});
  r.forEachBlock(1, [&](int64_t i, int64_t first, int64_t rows) {
    kernels::recurrentGruGates(expertGru(e, i, K), data(x) + first * K, K, data(hp) + first * s.H, rows,
                               data(gi) + first * G, data(gh) + first * G);
  });
  return kernels::recurrentGruRows(gi, gh, hp);
}

/// The experts' zero-state GRU over rows of gates [M, 3H], row m being slot m / per_slot's.
kernels::ZeroStateGruRows gruRows(const ExpertWeights& e, const Dims& s, const Routing& r, int64_t per_slot,
                                  const Tensor& gi) {
  return kernels::zeroStateGruRows(gi, data(e.b_hh), s.H, kernels::BiasRows{r.expert.data(), per_slot});
}

/// relu(W_1 h + b_1) per row, [M, H].
Tensor firstLayer(const ExpertWeights& e, const Dims& s, const Routing& r, int64_t per_slot,
                  const Tensor& h) {
  Tensor a1 = torch::empty({h.size(0), s.H});
  r.forEachBlock(per_slot, [&](int64_t i, int64_t first, int64_t rows) {
    learning::fillRows(data(a1) + first * s.H, rows, s.H, of(e.b1, i));
    learning::sgemm(false, false, rows, s.H, s.H, data(h) + first * s.H, s.H, of(e.w1, i), s.H, 1.0f,
                    data(a1) + first * s.H, s.H);
  });
  return a1.clamp_min_(0.0);
}

/// The perception module and the expert bias per slot, P_i(z) + b_i^E [T, |D|], with
/// f = tanh(a_i z + b_i) [T, |z|] for the backward pass; z read from x's first |z| columns.
AUVLAB_VECTOR_CLONES Tensor perception(const ExpertWeights& e, const Dims& s, const Routing& r,
                                       const Tensor& x, Tensor* f_out) {
  const int64_t T = r.slots(), ld = x.size(1);
  Tensor f = torch::empty({T, s.Z});
  float* __restrict Fp = data(f);
  for (int64_t t = 0; t < T; ++t) {
    const float* __restrict a = of(e.p_scale, r.expert[t]), * __restrict b = of(e.p_shift, r.expert[t]), * __restrict z = data(x) + t * ld;
    for (int64_t j = 0; j < s.Z; ++j) Fp[t * s.Z + j] = 2.0f * (a[j] * z[j] + b[j]);
  }
  tanhFromDoubled(f);
  Tensor p = torch::empty({T, s.D});
  r.forEachBlock(1, [&](int64_t i, int64_t first, int64_t rows) {
    learning::fillRows(data(p) + first * s.D, rows, s.D, of(e.bias, i));
    learning::sgemm(false, false, rows, s.D, s.Z, Fp + first * s.Z, s.Z, of(e.p_w, i), s.D, 1.0f,
                    data(p) + first * s.D, s.D);
  });
  if (f_out) *f_out = f;
  return p;
}

/// Q_final [B, |D|] += alpha_{b, i} q_i for slot values q [T, |D|].
AUVLAB_VECTOR_CLONES Tensor mixture(const Dims& s, const Gate& g, const float* q) {
  Tensor q_final = torch::zeros({s.B, s.D});
  const float* A = data(g.alpha);
  float* Q = data(q_final);
  const Routing& r = g.routing;
  for (int64_t t = 0; t < r.slots(); ++t) {
    const float a = A[r.row[t] * s.N + r.expert[t]];
    for (int64_t d = 0; d < s.D; ++d) Q[r.row[t] * s.D + d] += a * q[t * s.D + d];
  }
  return q_final;
}

// ---- the online pass: Q_final(z, d, c) for every d, with its backward ----

struct OnlineTape {
  Gate gate;
  Tensor x, ru, n, h, a1, f, q;  // per slot: [z; c], the GRU's activations, relu layer, tanh(a z + b), Q_i
  Tensor hp, gh;                 // per slot: h_{t-1} and the recurrent gates (zero-state: empty)

  /// The tape as tensors (the routing as int64), for an autograd node's saved data.
  std::vector<Tensor> items() const {
    const auto indices = [](const std::vector<int64_t>& v) {
      return torch::from_blob(const_cast<int64_t*>(v.data()), {static_cast<int64_t>(v.size())}, torch::kInt64)
          .clone();
    };
    const Routing& r = gate.routing;
    return {gate.alpha,
            gate.zn,
            gate.rstd.defined() ? gate.rstd : torch::empty({0}),
            gate.zw,
            x,
            ru,
            n,
            h,
            a1,
            f,
            q,
            indices(r.row),
            indices(r.expert),
            indices(r.offset),
            hp,
            gh};
  }
  static OnlineTape fromItems(const std::vector<Tensor>& v) {
    const auto indices = [](const Tensor& t) {
      return std::vector<int64_t>(t.data_ptr<int64_t>(), t.data_ptr<int64_t>() + t.numel());
    };
    OnlineTape tp;
    tp.gate.alpha = v[0];
    tp.gate.zn = v[1];
    tp.gate.rstd = v[2];
    tp.gate.zw = v[3];
    tp.x = v[4];
    tp.ru = v[5];
    tp.n = v[6];
    tp.h = v[7];
    tp.a1 = v[8];
    tp.f = v[9];
    tp.q = v[10];
    tp.gate.routing = Routing{indices(v[11]), indices(v[12]), indices(v[13])};
    tp.hp = v[14];
    tp.gh = v[15];
    return tp;
  }
};

}  // namespace
}  // namespace auvlab::dhea

namespace auvlab::dhea::kernels {
/// The experts' GRU form, picked once (expertGru): h_{t-1} as the passes read it, the slots' states into
/// the tape, and their backward.
struct ExpertGruForm {
  Tensor (*previous)(const ExpertWeights& e, const Dims& s, const Tensor& h_in);
  void (*forward)(const ExpertWeights& e, const Dims& s, const Tensor& h_prev, OnlineTape& tp);
  void (*backward)(const ExpertWeights& e, const Dims& s, const OnlineTape& tp, const Tensor& dh,
                   Gradients& g, Tensor& dx);
};
}  // namespace auvlab::dhea::kernels

namespace auvlab::dhea {
namespace {

/// The slots' GRU states into the tape from zero (h_in not read).
void zeroStateForward(const ExpertWeights& e, const Dims& s, const Tensor& /*h_in*/, OnlineTape& tp) {
  const kernels::ZeroStateGruRows gru =
      gruRows(e, s, tp.gate.routing, 1, inputGates(e, s, tp.gate.routing, tp.x));
  tp.ru = gru.ru;
  tp.n = gru.n;
  tp.h = gru.h;
  tp.hp = tp.gh = torch::empty({0});
}
/// The slots' GRU states into the tape from h_{t-1} = h_in [N, B, H].
void recurrentForward(const ExpertWeights& e, const Dims& s, const Tensor& h_in, OnlineTape& tp) {
  tp.hp = gatherStates(s, tp.gate.routing, h_in);
  const kernels::RecurrentGruRows gru = recurrentRows(e, s, tp.gate.routing, tp.x, tp.hp, tp.gh);
  tp.ru = gru.ru;
  tp.n = gru.n;
  tp.h = gru.h;
}

Tensor onlineForward(const ExpertWeights& e, const Dims& s, const Tensor& z, const Tensor& c,
                     const Tensor& h_in, OnlineTape& tp) {
  tp.gate = gateForward(e, s, z);
  const Routing& r = tp.gate.routing;
  tp.x = gatherInputs(s, r, z, &c);
  e.gru->forward(e, s, h_in, tp);
  tp.a1 = firstLayer(e, s, r, 1, tp.h);
  tp.q = perception(e, s, r, tp.x, &tp.f);  // P_i + b_i^E, then the MLP's output added (Eq. 28)
  r.forEachBlock(1, [&](int64_t i, int64_t first, int64_t rows) {
    float* q = data(tp.q) + first * s.D;
    const float* b2 = of(e.b2, i);
    for (int64_t k = 0; k < rows; ++k)
      for (int64_t d = 0; d < s.D; ++d) q[k * s.D + d] += b2[d];
    learning::sgemm(false, false, rows, s.D, s.H, data(tp.a1) + first * s.H, s.H, of(e.w2, i), s.D, 1.0f, q,
                    s.D);
  });
  return mixture(s, tp.gate, data(tp.q));
}

/// dL/dq_i per slot from dL/dQ_final, and dL/dalpha (what the mixture adds to the given one).
Tensor slotGradients(const Dims& s, const OnlineTape& tp, const float* dQf, Tensor& d_alpha) {
  const Routing& r = tp.gate.routing;
  Tensor dq = torch::zeros({r.slots(), s.D});
  if (!dQf) return dq;
  const float *A = data(tp.gate.alpha), *q = data(tp.q);
  float *dQ = data(dq), *dA = data(d_alpha);
  for (int64_t t = 0; t < r.slots(); ++t) {
    const int64_t b = r.row[t], i = r.expert[t];
    for (int64_t d = 0; d < s.D; ++d) dQ[t * s.D + d] = A[b * s.N + i] * dQf[b * s.D + d];
    dA[b * s.N + i] += dot(dQf + b * s.D, q + t * s.D, s.D);
  }
  return dq;
}

/// The MLP head's backward (Eq. 28's relu(W_1 h + b_1) W_2 + b_2): gradients of W_1, b_1, W_2, b_2
/// (none when g is null); returns dL/dh [T, H].
AUVLAB_VECTOR_CLONES Tensor headBackward(const ExpertWeights& e, const Dims& s, const OnlineTape& tp,
                                         const Tensor& dq, Gradients* g) {
  const Routing& r = tp.gate.routing;
  Tensor d_pre = torch::empty({r.slots(), s.H}), dh = torch::empty({r.slots(), s.H});
  float *dW2 = g ? g->of(e.w2) : nullptr, *db2 = g ? g->of(e.b2) : nullptr, *dW1 = g ? g->of(e.w1) : nullptr,
        *db1 = g ? g->of(e.b1) : nullptr;
  r.forEachBlock(1, [&](int64_t i, int64_t first, int64_t rows) {
    const float *dq_i = data(dq) + first * s.D, *a1 = data(tp.a1) + first * s.H;
    float* dp = data(d_pre) + first * s.H;
    if (g) {
      learning::sgemm(true, false, s.H, s.D, rows, a1, s.H, dq_i, s.D, 1.0f, of(dW2, e.w2, i), s.D);
      learning::addColumnSums(dq_i, rows, s.D, of(db2, e.b2, i));
    }
    learning::sgemm(false, true, rows, s.H, s.D, dq_i, s.D, of(e.w2, i), s.D, 0.0f, dp, s.H);
    for (int64_t k = 0; k < rows * s.H; ++k) dp[k] = a1[k] > 0.0f ? dp[k] : 0.0f;
    if (g) {
      learning::sgemm(true, false, s.H, s.H, rows, data(tp.h) + first * s.H, s.H, dp, s.H, 1.0f,
                      of(dW1, e.w1, i), s.H);
      learning::addColumnSums(dp, rows, s.H, of(db1, e.b1, i));
    }
    learning::sgemm(false, true, rows, s.H, s.H, dp, s.H, of(e.w1, i), s.H, 0.0f, data(dh) + first * s.H,
                    s.H);
  });
  return dh;
}

/// The perception module's backward: gradients of a_i, b_i, W_i^P and b_i^E; dL/dz per slot added to
/// dx [T, |z|].
AUVLAB_VECTOR_CLONES void perceptionBackward(const ExpertWeights& e, const Dims& s, const OnlineTape& tp,
                                             const Tensor& dq, float* dx, Gradients& g) {
  const Routing& r = tp.gate.routing;
  const int64_t ld = tp.x.size(1);
  Tensor df = torch::empty({r.slots(), s.Z});
  float *dPw = g.of(e.p_w), *dBias = g.of(e.bias), *dScale = g.of(e.p_scale), *dShift = g.of(e.p_shift);
  r.forEachBlock(1, [&](int64_t i, int64_t first, int64_t rows) {
    const float* dq_i = data(dq) + first * s.D;
    learning::sgemm(true, false, s.Z, s.D, rows, data(tp.f) + first * s.Z, s.Z, dq_i, s.D, 1.0f,
                    of(dPw, e.p_w, i), s.D);
    learning::addColumnSums(dq_i, rows, s.D, of(dBias, e.bias, i));
    learning::sgemm(false, true, rows, s.Z, s.D, dq_i, s.D, of(e.p_w, i), s.D, 0.0f, data(df) + first * s.Z,
                    s.Z);
  });
  const float *F = data(tp.f), *X = data(tp.x), *dF = data(df);
  for (int64_t t = 0; t < r.slots(); ++t) {
    const int64_t i = r.expert[t];
    const float* a = of(e.p_scale, i);
    float *d_a = of(dScale, e.p_scale, i), *d_b = of(dShift, e.p_shift, i);
    for (int64_t j = 0; j < s.Z; ++j) {
      const float f = F[t * s.Z + j], d_pre = dF[t * s.Z + j] * (1.0f - f * f);
      d_a[j] += d_pre * X[t * ld + j];
      d_b[j] += d_pre;
      dx[t * s.Z + j] += d_pre * a[j];
    }
  }
}

/// The input gates' backward: gradients of W_ih, b_ih and b_hh's r and u parts; dL/dz per slot added
/// to dx [T, |z|].
void inputGatesBackward(const ExpertWeights& e, const Dims& s, const OnlineTape& tp, const Tensor& d_gates,
                        float* d_b_hh, float* dx, Gradients& g) {
  const int64_t G = 3 * s.H, K = tp.x.size(1);
  float *dW = g.of(e.w_ih), *db_ih = g.of(e.b_ih);
  tp.gate.routing.forEachBlock(1, [&](int64_t i, int64_t first, int64_t rows) {
    const float* dg = data(d_gates) + first * G;
    learning::sgemm(true, false, K, G, rows, data(tp.x) + first * K, K, dg, G, 1.0f, of(dW, e.w_ih, i), G);
    kernels::foldGateBiasBackward(dg, rows, s.H, of(db_ih, e.b_ih, i), of(d_b_hh, e.b_hh, i));
    learning::sgemm(false, true, rows, s.Z, G, dg, G, of(e.w_ih, i), G, 1.0f, dx + first * s.Z, s.Z);
  });
}

/// The recurrent GRU's backward with its gates' per expert block: gradients of W_ih, W_hh, b_ih, b_hh
/// (none when g is null); dL/d[z; c] per slot written to dxc [T, |z| + |c|] (h_{t-1} gets none: it is
/// replay's stored state).
void recurrentBackward(const ExpertWeights& e, const Dims& s, const OnlineTape& tp, const Tensor& dh,
                       Gradients* g, float* dxc) {
  const kernels::RecurrentGruGateGradients d =
      kernels::recurrentGruRowsBackward({tp.ru, tp.n, tp.h}, tp.gh, tp.hp, dh, nullptr);
  const int64_t K = tp.x.size(1), G = 3 * s.H;
  float *dW_ih = g ? g->of(e.w_ih) : nullptr, *dW_hh = g ? g->of(e.w_hh) : nullptr,
        *db_ih = g ? g->of(e.b_ih) : nullptr, *db_hh = g ? g->of(e.b_hh) : nullptr;
  tp.gate.routing.forEachBlock(1, [&](int64_t i, int64_t first, int64_t rows) {
    const kernels::GruGradients grads = g ? kernels::GruGradients{of(dW_ih, e.w_ih, i), of(dW_hh, e.w_hh, i),
                                                                  of(db_ih, e.b_ih, i), of(db_hh, e.b_hh, i)}
                                          : kernels::GruGradients{};
    kernels::recurrentGruGatesBackward(expertGru(e, i, K), grads, data(tp.x) + first * K, K,
                                       data(tp.hp) + first * s.H, rows, data(d.d_gi) + first * G,
                                       data(d.d_gh) + first * G, dxc + first * K, K, false, nullptr);
  });
}

/// The GRU's backward from dL/dh [T, H] through the input gates: the GRU's parameters' gradients,
/// dL/dz per slot added to dx [T, |z|]. Zero-state and recurrent.
void zeroStateBackward(const ExpertWeights& e, const Dims& s, const OnlineTape& tp, const Tensor& dh,
                       Gradients& g, Tensor& dx) {
  float* d_b_hh = g.of(e.b_hh);
  const kernels::ZeroStateGruRows gru{tp.ru, tp.n, tp.h};
  const Tensor d_gates = kernels::zeroStateGruBackward(gru, dh, data(e.b_hh), d_b_hh, s.H,
                                                       kernels::BiasRows{tp.gate.routing.expert.data(), 1});
  inputGatesBackward(e, s, tp, d_gates, d_b_hh, data(dx), g);
}
void recurrentGruBackward(const ExpertWeights& e, const Dims& s, const OnlineTape& tp, const Tensor& dh,
                          Gradients& g, Tensor& dx) {
  const Tensor dxc = torch::empty({tp.gate.routing.slots(), tp.x.size(1)});
  recurrentBackward(e, s, tp, dh, &g, data(dxc));
  dx.add_(dxc.narrow(1, 0, s.Z));
}

void onlineBackward(const ExpertWeights& e, const Dims& s, const OnlineTape& tp, const Tensor& dQf,
                    const Tensor& dAlpha, float* dz, Gradients& g) {
  Tensor d_alpha = dAlpha.defined() ? dAlpha.contiguous().clone() : torch::zeros({s.B, s.N});
  const Tensor dQ = dQf.defined() ? dQf.contiguous() : Tensor();
  const Tensor dq = slotGradients(s, tp, dQ.defined() ? data(dQ) : nullptr, d_alpha);
  gateBackward(e, s, tp.gate, data(d_alpha), dz, g);
  const Routing& r = tp.gate.routing;
  Tensor dx = torch::zeros({r.slots(), s.Z});
  perceptionBackward(e, s, tp, dq, data(dx), g);
  e.gru->backward(e, s, tp, headBackward(e, s, tp, dq, &g), g, dx);
  const float* dX = data(dx);
  for (int64_t t = 0; t < r.slots(); ++t)
    for (int64_t j = 0; j < s.Z; ++j) dz[r.row[t] * s.Z + j] += dX[t * s.Z + j];
}

/// Q_final(z_j, d_j, c_j) [B] from Q_final [B, |D|], and the backward's scatter of its gradient.
Tensor takenColumn(const Tensor& q_final, const Tensor& d) {
  Tensor q = torch::empty({q_final.size(0)});
  const int64_t D = q_final.size(1), *pick = d.data_ptr<int64_t>();
  for (int64_t b = 0; b < q.size(0); ++b) data(q)[b] = data(q_final)[b * D + pick[b]];
  return q;
}
Tensor takenColumnBackward(const Tensor& dq, const Tensor& d, int64_t D) {
  Tensor dq_final = torch::zeros({dq.size(0), D});
  const Tensor g = dq.contiguous();
  const int64_t* pick = d.data_ptr<int64_t>();
  for (int64_t b = 0; b < dq.size(0); ++b) data(dq_final)[b * D + pick[b]] = data(g)[b];
  return dq_final;
}

struct FusedExpertsFunction : torch::autograd::Function<FusedExpertsFunction> {
  // d not empty: the output is Q_final's column d_j per row (the taken maneuver), [B]; else all of it.
  // h_in empty: zero-state GRUs; else h_{t-1} [N, B, H] (no gradient: replay's stored state).
  static variable_list forward(AutogradContext* ctx, const Tensor& z, const Tensor& c, const Tensor& d,
                               const Tensor& h_in, const Tensor& anchor, const ExpertWeights* e) {
    (void)anchor;  // connects the node to the parameters (kernels::gradientAnchor); they are read through e
    const Dims s(*e, z.size(0));
    OnlineTape tp;
    Tensor q_final = onlineForward(*e, s, z.contiguous(), c.contiguous(), h_in, tp);
    ctx->saved_data["tape"] = tp.items();
    ctx->saved_data["taken"] = d;
    // The weights outlive the node: the model owns them and the learner runs the backward within its update.
    ctx->saved_data["experts"] = reinterpret_cast<int64_t>(e);
    // alpha is an output of the node: a copy, not the tape's own tensor.
    return {d.numel() > 0 ? takenColumn(q_final, d) : q_final, tp.gate.alpha.clone()};
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    auto* e = reinterpret_cast<const ExpertWeights*>(ctx->saved_data["experts"].toInt());
    const OnlineTape tp = OnlineTape::fromItems(ctx->saved_data["tape"].toTensorVector());
    const Tensor d = ctx->saved_data["taken"].toTensor();
    const Dims s(*e, tp.gate.alpha.size(0));
    const Tensor dq = d.numel() > 0 && grads[0].defined() ? takenColumnBackward(grads[0], d, s.D) : grads[0];
    Tensor dz = torch::zeros({s.B, s.Z});
    Gradients g;
    onlineBackward(*e, s, tp, dq, grads[1], data(dz), g);
    return {dz, Tensor(), Tensor(), Tensor(), Tensor(), Tensor()};  // c, d, h_in get none; the parameters'
                                                                    // are in .grad
  }
};

/// The GRUs' h_{t-1} as the passes read it: for zero-state GRUs none (an empty tensor: an autograd
/// node's inputs are defined tensors); for recurrent ones h_in [N, B, H] contiguous (zeros when not
/// given: the start of an episode).
Tensor zeroStatePrevious(const ExpertWeights& /*e*/, const Dims& /*s*/, const torch::Tensor& h_in) {
  TORCH_CHECK(!h_in.defined(), "fused experts: a GRU state given to zero-state GRUs");
  return torch::empty({0});
}
Tensor recurrentPrevious(const ExpertWeights& /*e*/, const Dims& s, const torch::Tensor& h_in) {
  if (!h_in.defined()) return torch::zeros({s.N, s.B, s.H});
  TORCH_CHECK(h_in.sizes() == torch::IntArrayRef({s.N, s.B, s.H}) && !h_in.requires_grad(),
              "fused experts: h_{t-1} must be [N, B, H] and get no gradient");
  return h_in.contiguous();
}

constexpr kernels::ExpertGruForm kZeroStateExpertGru{zeroStatePrevious, zeroStateForward, zeroStateBackward},
    kRecurrentExpertGru{recurrentPrevious, recurrentForward, recurrentGruBackward};
}  // namespace

const kernels::ExpertGruForm& expertGru(bool recurrent) {
  return recurrent ? kRecurrentExpertGru : kZeroStateExpertGru;
}

std::pair<torch::Tensor, torch::Tensor> fusedExpertsForward(const ExpertWeights& experts,
                                                            const torch::Tensor& z, const torch::Tensor& c,
                                                            const torch::Tensor& d_in,
                                                            const torch::Tensor& h_in) {
  TORCH_CHECK(!c.requires_grad(), "fusedExpertsForward: c gets no gradient");
  const Dims s(experts, z.size(0));
  const Tensor h_prev = experts.gru->previous(experts, s, h_in);
  // An autograd node's inputs must be defined tensors: "every maneuver" is an empty d, zero state an empty h.
  const Tensor d = d_in.defined() ? d_in.to(torch::kInt64).contiguous() : torch::empty({0}, torch::kInt64);
  const Tensor anchor = kernels::gradientAnchor(experts.parameters);
  if (torch::GradMode::is_enabled() && (z.requires_grad() || anchor.defined())) {
    const variable_list out = FusedExpertsFunction::apply(z, c, d, h_prev, anchor, &experts);
    return {out[0], out[1]};
  }
  OnlineTape tp;
  const Tensor q_final = onlineForward(experts, s, z.contiguous(), c.contiguous(), h_prev, tp);
  return {d.numel() > 0 ? takenColumn(q_final, d) : q_final, tp.gate.alpha};
}

torch::Tensor fusedExpertStates(const ExpertWeights& e, const torch::Tensor& z_in, const torch::Tensor& c_in,
                                const torch::Tensor& h_in) {
  // Every expert advances on every row (an expert selected later has its history): a routing that
  // gives expert i all B rows, then the recurrent kernel per expert block.
  TORCH_CHECK(e.recurrent(), "fusedExpertStates: recurrent GRUs only");
  const Tensor z = z_in.contiguous(), c = c_in.contiguous();
  const Dims s(e, z.size(0));
  Routing r;
  for (int64_t i = 0; i < s.N; ++i) {
    r.offset.push_back(r.slots());
    for (int64_t b = 0; b < s.B; ++b) {
      r.row.push_back(b);
      r.expert.push_back(i);
    }
  }
  r.offset.push_back(r.slots());
  const Tensor hp = recurrentPrevious(e, s, h_in).view({s.N * s.B, s.H});  // slot order is expert-major
  Tensor gh;
  return recurrentRows(e, s, r, gatherInputs(s, r, z, &c), hp, gh).h.view({s.N, s.B, s.H});
}

std::pair<torch::Tensor, torch::Tensor> fusedTakenWithActionGradient(const ExpertWeights& e,
                                                                     const torch::Tensor& z_in,
                                                                     const torch::Tensor& c_in,
                                                                     const torch::Tensor& d_in,
                                                                     const torch::Tensor& h_in) {
  // Reverse mode from Q_final(z_j, d_j, c_j) to c_j alone: dQ/dq_i = alpha_i on column d_j, back through
  // the head (relu(W_1 h + b_1) W_2), the GRU and its input gates, keeping only the c columns of
  // dL/d[z; c]. No parameter gradient, no gate backward (alpha does not depend on c).
  TORCH_CHECK(e.recurrent(), "fusedTakenWithActionGradient: recurrent GRUs only");
  const Tensor z = z_in.contiguous(), c = c_in.contiguous(), d = d_in.to(torch::kInt64).contiguous();
  const Dims s(e, z.size(0));
  OnlineTape tp;
  const Tensor q = takenColumn(onlineForward(e, s, z, c, recurrentPrevious(e, s, h_in), tp), d);
  Tensor d_alpha = torch::zeros({s.B, s.N});  // not needed: alpha does not depend on c
  const Tensor pick = takenColumnBackward(torch::ones({s.B}), d, s.D);
  const Tensor dq = slotGradients(s, tp, data(pick), d_alpha);
  const Routing& r = tp.gate.routing;
  const int64_t K = tp.x.size(1);
  const Tensor dxc = torch::empty({r.slots(), K});
  recurrentBackward(e, s, tp, headBackward(e, s, tp, dq, nullptr), nullptr, data(dxc));
  Tensor dc = torch::zeros({s.B, s.P});
  const float* dXC = data(dxc);
  float* dC = data(dc);
  for (int64_t t = 0; t < r.slots(); ++t)
    for (int64_t p = 0; p < s.P; ++p) dC[r.row[t] * s.P + p] += dXC[t * K + s.Z + p];
  return {q, dc};
}

std::pair<torch::Tensor, torch::Tensor> fusedMaskedQ(const ExpertWeights& e, const torch::Tensor& z_in,
                                                     const torch::Tensor& c_in) {
  // Pass d sees only c_d: its gates are the shared z part plus c_d times row d of W_ih,c (hold: none).
  // Slot t's pass d is row t |D| + d of the GRU and the first layer; pass d keeps output column d.
  const Tensor z = z_in.contiguous(), c = c_in.contiguous();
  const Dims s(e, z.size(0));
  const Gate g = gateForward(e, s, z);
  const Routing& r = g.routing;
  const int64_t T = r.slots(), G = 3 * s.H;
  const Tensor x = gatherInputs(s, r, z, nullptr), gz = inputGates(e, s, r, x);
  Tensor gi = torch::empty({T * s.D, G});
  const float *C = data(c), *GZ = data(gz);
  float* GI = data(gi);
  for (int64_t t = 0; t < T; ++t)
    for (int64_t d = 0; d < s.D; ++d) {
      float* row = GI + (t * s.D + d) * G;
      std::memcpy(row, GZ + t * G, sizeof(float) * static_cast<std::size_t>(G));
      if (d >= s.P) continue;
      const float cd = C[r.row[t] * s.P + d], *w = of(e.w_ih, r.expert[t]) + (s.Z + d) * G;
      for (int64_t j = 0; j < G; ++j) row[j] += cd * w[j];
    }
  const Tensor a1 = firstLayer(e, s, r, s.D, gruRows(e, s, r, s.D, gi).h);
  Tensor q = perception(e, s, r, x, nullptr);
  float* Q = data(q);
  const float* A1 = data(a1);
  for (int64_t t = 0; t < T; ++t) {
    const float *b2 = of(e.b2, r.expert[t]), *w2 = of(e.w2, r.expert[t]);
    for (int64_t d = 0; d < s.D; ++d)
      Q[t * s.D + d] += b2[d] + dot(A1 + (t * s.D + d) * s.H, w2 + d, s.H, s.D);
  }
  return {mixture(s, g, data(q)), g.alpha};
}

std::pair<torch::Tensor, torch::Tensor> fusedTakenWithParameterGradient(const ExpertWeights& e,
                                                                        const torch::Tensor& z_in,
                                                                        const torch::Tensor& c_in,
                                                                        const torch::Tensor& d_in) {
  // Row j sees only c_{j,d_j}: along the unit tangent e_{d_j} the gates move by row d_j of W_ih,c, and
  // the chain rule runs through the GRU, the first layer and column d_j of W_2 (forward mode).
  const Tensor z = z_in.contiguous(), c = c_in.contiguous(), dsel = d_in.to(torch::kInt64).contiguous();
  const Dims s(e, z.size(0));
  const Gate g = gateForward(e, s, z);
  const Routing& r = g.routing;
  const int64_t T = r.slots(), G = 3 * s.H, H = s.H;
  const int64_t* D_of = dsel.data_ptr<int64_t>();
  const Tensor x = gatherInputs(s, r, z, nullptr);
  Tensor gi = inputGates(e, s, r, x);
  std::vector<const float*> tangent(static_cast<std::size_t>(T),
                                    nullptr);  // the gates' tangent: a row of W_ih,c
  const float* C = data(c);
  float* GI = data(gi);
  for (int64_t t = 0; t < T; ++t) {
    const int64_t d = D_of[r.row[t]];
    if (d >= s.P) continue;  // hold: no parameter
    const float cd = C[r.row[t] * s.P + d], *w = of(e.w_ih, r.expert[t]) + (s.Z + d) * G;
    for (int64_t j = 0; j < G; ++j) GI[t * G + j] += cd * w[j];
    tangent[static_cast<std::size_t>(t)] = w;
  }
  const kernels::ZeroStateGruRows gru = gruRows(e, s, r, 1, gi);
  Tensor t_h = torch::zeros({T, H});
  const float *RU = data(gru.ru), *Nn = data(gru.n);
  float* TH = data(t_h);
  for (int64_t t = 0; t < T; ++t) {
    const float *b_hn = of(e.b_hh, r.expert[t]) + 2 * H, *tg = tangent[static_cast<std::size_t>(t)];
    if (!tg) continue;
    for (int64_t j = 0; j < H; ++j) {
      const float rr = RU[t * 2 * H + j], u = RU[t * 2 * H + H + j], n = Nn[t * H + j];
      const float t_r = rr * (1.0f - rr) * tg[j], t_u = u * (1.0f - u) * tg[H + j];
      const float t_n = (1.0f - n * n) * (tg[2 * H + j] + t_r * b_hn[j]);
      TH[t * H + j] = t_n * (1.0f - u) - t_u * n;
    }
  }
  const Tensor a1 = firstLayer(e, s, r, 1, gru.h);
  Tensor t_a1 = torch::empty({T, H});
  r.forEachBlock(1, [&](int64_t i, int64_t first, int64_t rows) {
    learning::sgemm(false, false, rows, H, H, data(t_h) + first * H, H, of(e.w1, i), H, 0.0f,
                    data(t_a1) + first * H, H);
  });
  const Tensor p = perception(e, s, r, x, nullptr);
  Tensor q = torch::zeros({s.B}), dq = torch::zeros({s.B, s.P});
  const float *A = data(g.alpha), *A1 = data(a1), *TA1 = data(t_a1), *Pp = data(p);
  float *Q = data(q), *dQ = data(dq);
  for (int64_t t = 0; t < T; ++t) {
    const int64_t b = r.row[t], i = r.expert[t], d = D_of[b];
    const float a = A[b * s.N + i], *w2 = of(e.w2, i) + d, *a1_t = A1 + t * H, *ta1_t = TA1 + t * H;
    Q[b] += a * (of(e.b2, i)[d] + dot(a1_t, w2, H, s.D) + Pp[t * s.D + d]);
    if (d >= s.P) continue;
    float t_q = 0.0f;  // relu's derivative: the first layer's rows that are positive
    for (int64_t j = 0; j < H; ++j) t_q += a1_t[j] > 0.0f ? ta1_t[j] * w2[j * s.D] : 0.0f;
    dQ[b * s.P + d] += a * t_q;
  }
  return {q, dq};
}

}  // namespace auvlab::dhea
