#include "fused_actor.h"

#include <vector>

#include "kernel_support.h"
#include "recurrent_gru_kernel.h"
#include "zero_state_gru_kernel.h"

namespace auvlab::dhea {
namespace {
using namespace kernels;  // data, Gradients, and the torch names below

/// A layer's backward (kernels::denseBackward): returns dX [rows, in].
Tensor layerBackward(const Tensor& dy, const Tensor& x, const Dense& l, Gradients& g) {
  Tensor dx = torch::empty({dy.size(0), l.weight.size(1)});
  denseBackward(dy, x, l, g, data(dx));
  return dx;
}

/// The pass's intermediates, for the backward: the input, the GRU's activations, both relu layers and c;
/// with a recurrent state also h_{t-1} and the recurrent gates (empty from a zero state).
struct ActorTape {
  Tensor x, ru, n, h, a1, a2, c, hp, gh;
  std::vector<Tensor> items() const { return {x, ru, n, h, a1, a2, c, hp, gh}; }
  static ActorTape fromItems(const std::vector<Tensor>& v) {
    return {v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]};
  }
};

/// The actor's GRUCell as the recurrent kernel reads it (torch's layout).
kernels::GruWeights gruWeights(const ActorWeights& a) {
  return {data(a.w_ih), data(a.w_hh), data(a.b_ih), data(a.b_hh), a.w_ih.size(1), a.hidden, false};
}

// ---- the GRU's two forms (ActorGruForm), each a state, a forward into the tape and a backward ----

/// From a zero state: the recurrent product vanishes and the recurrent biases fold into the input gates.
Tensor zeroStatePrevious(const Tensor& /*h_prev*/) {
  return torch::empty({0});  // an autograd node's inputs are defined tensors: "from zero" is empty
}
void zeroStateForward(const ActorWeights& a, const Tensor& x, const Tensor& /*h_prev*/, ActorTape& tp) {
  const int64_t H = a.hidden;
  tp.x = x;
  std::vector<float> fold(static_cast<std::size_t>(3 * H));
  kernels::foldGateBias(data(a.b_ih), data(a.b_hh), H, fold.data());
  const kernels::ZeroStateGruRows g =
      kernels::zeroStateGruRows(dense(x, a.w_ih, fold.data()), data(a.b_hh), H, {});
  tp.ru = g.ru;
  tp.n = g.n;
  tp.h = g.h;
  tp.hp = tp.gh = torch::empty({0});
}
void zeroStateBackward(const ActorWeights& a, const ActorTape& tp, const Tensor& dh, Gradients& g) {
  const int64_t H = a.hidden, B = tp.x.size(0);
  float* d_b_hh = g.of(a.b_hh);
  const Tensor d_gates = kernels::zeroStateGruBackward({tp.ru, tp.n, tp.h}, dh, data(a.b_hh), d_b_hh, H, {});
  denseBackward(data(d_gates), B, data(tp.x), tp.x.size(1), a.w_ih, g.of(a.w_ih), nullptr, nullptr);
  kernels::foldGateBiasBackward(data(d_gates), B, H, g.of(a.b_ih), d_b_hh);
}

/// From h_prev (Eq. 24), which a recurrent actor must be given.
Tensor recurrentPrevious(const Tensor& h_prev) {
  TORCH_CHECK(h_prev.defined() && h_prev.numel() > 0,
              "fusedActorForward: a recurrent actor steps from h_prev");
  return h_prev.contiguous();
}
void recurrentForward(const ActorWeights& a, const Tensor& x, const Tensor& h_prev, ActorTape& tp) {
  tp.x = x;
  tp.hp = h_prev;
  const kernels::RecurrentGruRows g = kernels::recurrentGruForward(gruWeights(a), x, h_prev, &tp.gh);
  tp.ru = g.ru;
  tp.n = g.n;
  tp.h = g.h;
}
void recurrentBackward(const ActorWeights& a, const ActorTape& tp, const Tensor& dh, Gradients& g) {
  // x and h_{t-1} get no gradient (the stored state is replay's)
  const kernels::GruGradients d{g.of(a.w_ih), g.of(a.w_hh), g.of(a.b_ih), g.of(a.b_hh)};
  kernels::recurrentGruBackward(gruWeights(a), d, {tp.ru, tp.n, tp.h}, tp.gh, tp.x, tp.hp, dh, nullptr,
                                nullptr);
}
}  // namespace
}  // namespace auvlab::dhea

namespace auvlab::dhea::kernels {
/// The actor GRU's form, picked once (actorGru).
struct ActorGruForm {
  Tensor (*previous)(const Tensor& h_prev);  // h_{t-1} as the passes read it
  void (*forward)(const ActorWeights& a, const Tensor& x, const Tensor& h_prev, ActorTape& tp);
  void (*backward)(const ActorWeights& a, const ActorTape& tp, const Tensor& dh, Gradients& g);
};
}  // namespace auvlab::dhea::kernels

namespace auvlab::dhea {
namespace {
constexpr kernels::ActorGruForm kZeroStateActorGru{zeroStatePrevious, zeroStateForward, zeroStateBackward},
    kRecurrentActorGru{recurrentPrevious, recurrentForward, recurrentBackward};

Tensor actorForward(const ActorWeights& a, const Tensor& x, const Tensor& h_prev, ActorTape& tp) {
  a.gru->forward(a, x, h_prev, tp);
  tp.a1 = dense(tp.h, a.fc1).clamp_min_(0.0);
  tp.a2 = dense(tp.a1, a.fc2).clamp_min_(0.0);
  tp.c = dense(tp.a2, a.out);
  a.bound->forward(tp.c);  // Eq. 25
  return tp.c;
}

/// Eq. 25's tanh bound and no bound (inverting gradients bound c in the update), forward and backward.
void tanhForward(Tensor& c) {
  c.tanh_();
}
void tanhBackward(Tensor& dc, const Tensor& c) {
  float* D = data(dc);
  const float* C = data(c);
  for (int64_t k = 0; k < dc.numel(); ++k) D[k] *= 1.0f - C[k] * C[k];
}
void unbounded(Tensor& /*c*/) {}
void unboundedBackward(Tensor& /*dc*/, const Tensor& /*c*/) {}
constexpr ActorBound kTanhBound{tanhForward, tanhBackward}, kUnbounded{unbounded, unboundedBackward};

/// dL/d(pre-activation) from dL/d(relu output), in place: zero where the layer's output is.
void reluBackward(Tensor& d, const Tensor& y) {
  float* D = data(d);
  const float* Y = data(y);
  for (int64_t k = 0; k < d.numel(); ++k) D[k] = Y[k] > 0.0f ? D[k] : 0.0f;
}

void actorBackward(const ActorWeights& a, const ActorTape& tp, const Tensor& dc_in, Gradients& g) {
  Tensor dc = dc_in.contiguous().clone();
  a.bound->backward(dc, tp.c);
  Tensor da2 = layerBackward(dc, tp.a2, a.out, g);
  reluBackward(da2, tp.a2);
  Tensor da1 = layerBackward(da2, tp.a1, a.fc2, g);
  reluBackward(da1, tp.a1);
  a.gru->backward(a, tp, layerBackward(da1, tp.h, a.fc1, g), g);
}

struct FusedActorFunction : torch::autograd::Function<FusedActorFunction> {
  static Tensor forward(AutogradContext* ctx, const Tensor& x, const Tensor& h_prev, const Tensor& anchor,
                        const ActorWeights* a) {
    (void)anchor;  // connects the node to the parameters (kernels::gradientAnchor); they are read through a
    ActorTape tp;
    Tensor c =
        actorForward(*a, x.contiguous(), h_prev, tp).clone();  // an output of the node: not the tape's own
    ctx->saved_data["tape"] = tp.items();
    // The weights outlive the node: the model owns them and the learner runs the backward within its update.
    ctx->saved_data["actor"] = reinterpret_cast<int64_t>(a);
    return c;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    auto* a = reinterpret_cast<const ActorWeights*>(ctx->saved_data["actor"].toInt());
    Gradients g;
    actorBackward(*a, ActorTape::fromItems(ctx->saved_data["tape"].toTensorVector()), grads[0], g);
    return {Tensor(), Tensor(), Tensor(), Tensor()};  // x and h_prev get none; the parameters' are in .grad
  }
};
}  // namespace

const kernels::ActorBound& actorBound(bool tanh_output) {
  return tanh_output ? kTanhBound : kUnbounded;
}

const kernels::ActorGruForm& actorGru(bool recurrent) {
  return recurrent ? kRecurrentActorGru : kZeroStateActorGru;
}

torch::Tensor fusedActorForward(const kernels::ActorWeights& actor, const torch::Tensor& x,
                                const torch::Tensor& h_prev, torch::Tensor* h_out) {
  TORCH_CHECK(!x.requires_grad() && !(h_prev.defined() && h_prev.requires_grad()),
              "fusedActorForward: x and h_prev get no gradient");
  const Tensor anchor = kernels::gradientAnchor(actor.parameters);
  const Tensor h = actor.gru->previous(h_prev);
  if (torch::GradMode::is_enabled() && anchor.defined()) {
    TORCH_CHECK(!h_out, "fusedActorForward: h_t of a recorded pass is not an output");
    return FusedActorFunction::apply(x, h, anchor, &actor);
  }
  ActorTape tp;
  Tensor c = actorForward(actor, x.contiguous(), h, tp);
  if (h_out) *h_out = tp.h;
  return c;
}

}  // namespace auvlab::dhea
