#include "fused_actor.h"

#include <vector>

#include "kernel_support.h"
#include "network.h"
#include "zero_state_gru_kernel.h"

namespace auvlab::dhea {
namespace {
using namespace kernels;  // data, Gradients, and the torch names below

/// A layer's backward (kernels::denseBackward): returns dX [rows, in].
Tensor layerBackward(const Tensor& dy, const Tensor& x, const torch::nn::LinearImpl& l, Gradients& g) {
  Tensor dx = torch::empty({dy.size(0), l.weight.size(1)});
  denseBackward(dy, x, l, g, data(dx));
  return dx;
}

/// The pass's intermediates, for the backward: the input, the GRU's activations, both relu layers and c.
struct ActorTape {
  Tensor x, ru, n, h, a1, a2, c;
  std::vector<Tensor> items() const { return {x, ru, n, h, a1, a2, c}; }
  static ActorTape fromItems(const std::vector<Tensor>& v) {
    return {v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
  }
};

Tensor actorForward(const ActorImpl& a, const Tensor& x, ActorTape& tp) {
  const int64_t H = a.hidden;
  const auto& gru = *a.gru;
  std::vector<float> fold(static_cast<std::size_t>(3 * H));
  kernels::foldGateBias(data(gru.bias_ih), data(gru.bias_hh), H, fold.data());
  const kernels::ZeroStateGruRows g =
      kernels::zeroStateGruRows(dense(x, gru.weight_ih, fold.data()), data(gru.bias_hh), H, {});
  tp = {x, g.ru, g.n, g.h, dense(g.h, *a.fc1).clamp_min_(0.0), Tensor(), Tensor()};
  tp.a2 = dense(tp.a1, *a.fc2).clamp_min_(0.0);
  tp.c = dense(tp.a2, *a.out);
  if (a.tanh_output) tp.c.tanh_();  // Eq. 25
  return tp.c;
}

/// dL/d(pre-activation) from dL/d(relu output), in place: zero where the layer's output is.
void reluBackward(Tensor& d, const Tensor& y) {
  float* D = data(d);
  const float* Y = data(y);
  for (int64_t k = 0; k < d.numel(); ++k) D[k] = Y[k] > 0.0f ? D[k] : 0.0f;
}

void actorBackward(const ActorImpl& a, const ActorTape& tp, const Tensor& dc_in, Gradients& g) {
  const int64_t H = a.hidden, B = tp.x.size(0);
  Tensor dc = dc_in.contiguous().clone();
  if (a.tanh_output) {
    float* D = data(dc);
    const float* C = data(tp.c);
    for (int64_t k = 0; k < dc.numel(); ++k) D[k] *= 1.0f - C[k] * C[k];
  }
  Tensor da2 = layerBackward(dc, tp.a2, *a.out, g);
  reluBackward(da2, tp.a2);
  Tensor da1 = layerBackward(da2, tp.a1, *a.fc2, g);
  reluBackward(da1, tp.a1);
  const Tensor dh = layerBackward(da1, tp.h, *a.fc1, g);
  const auto& gru = *a.gru;
  float* d_b_hh = g.of(gru.bias_hh);
  const Tensor d_gates =
      kernels::zeroStateGruBackward({tp.ru, tp.n, tp.h}, dh, data(gru.bias_hh), d_b_hh, H, {});
  denseBackward(data(d_gates), B, data(tp.x), tp.x.size(1), gru.weight_ih, g.of(gru.weight_ih), nullptr,
                nullptr);
  kernels::foldGateBiasBackward(data(d_gates), B, H, g.of(gru.bias_ih), d_b_hh);
}

struct FusedActorFunction : torch::autograd::Function<FusedActorFunction> {
  static Tensor forward(AutogradContext* ctx, const Tensor& x, const Tensor& anchor, ActorImpl* a) {
    (void)anchor;  // connects the node to the parameters (kernels::gradientAnchor); they are read through a
    ActorTape tp;
    Tensor c = actorForward(*a, x.contiguous(), tp).clone();  // an output of the node: not the tape's own
    ctx->saved_data["tape"] = tp.items();
    // The module outlives the node: the learner owns both and runs the backward within its update.
    ctx->saved_data["actor"] = reinterpret_cast<int64_t>(a);
    return c;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    auto* a = reinterpret_cast<ActorImpl*>(ctx->saved_data["actor"].toInt());
    Gradients g;
    actorBackward(*a, ActorTape::fromItems(ctx->saved_data["tape"].toTensorVector()), grads[0], g);
    return {Tensor(), Tensor(), Tensor()};  // x gets none; the parameters' are in .grad
  }
};
}  // namespace

torch::Tensor fusedActorForward(ActorImpl& actor, const torch::Tensor& x, torch::Tensor* h_out) {
  TORCH_CHECK(!x.requires_grad(), "fusedActorForward: x gets no gradient");
  const Tensor anchor = kernels::gradientAnchor(actor.parameter_list);
  if (torch::GradMode::is_enabled() && anchor.defined()) {
    TORCH_CHECK(!h_out, "fusedActorForward: h_t of a recorded pass is not an output");
    return FusedActorFunction::apply(x, anchor, &actor);
  }
  ActorTape tp;
  Tensor c = actorForward(actor, x.contiguous(), tp);
  if (h_out) *h_out = tp.h;
  return c;
}

}  // namespace auvlab::dhea
