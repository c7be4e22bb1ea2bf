#include "dhea_reference.h"

#include <vector>

#include "dnnl_gemm.h"

namespace auvlab::dhea::reference {
namespace F = torch::nn::functional;
using learning::applyLinear;
using learning::batchedMatmul;
using learning::linear;

torch::Tensor tokens(DheaEncoderImpl& e, const torch::Tensor& s) {
  // Semantic decomposition (Sec. 5.1 Step 2): the groups [s_sp; s_mot; s_bar; s_noise] in column order.
  const NetworkConfig& c = e.c;
  const torch::Tensor input = c.centered_input ? e.grouped(s) * 2.0 - 1.0 : e.grouped(s);
  const auto parts =
      input.split_with_sizes({c.group_sizes[0], c.group_sizes[1], c.group_sizes[2], c.group_sizes[3]}, 1);
  const torch::Tensor h[4] = {e.space(parts[0]), e.motion(parts[1]), e.barrier(parts[2]), e.noise(parts[3])};
  std::vector<torch::Tensor> t;
  for (std::size_t i = 0; i < 4; ++i)
    t.push_back(applyLinear(*e.token_projections[i]->as<torch::nn::Linear>(), h[i]));
  return torch::stack(t, 0);  // T = [t_s; t_m; t_b; t_n], sequence first
}

torch::Tensor encode(DheaEncoderImpl& e, const torch::Tensor& s) {
  const double p = e.c.dropout;
  const bool training = e.is_training();
  const torch::Tensor T = tokens(e, s);
  const torch::Tensor M = e.attention(T);                     // Eq. 18-20
  const torch::Tensor z1 = F::gelu(applyLinear(*e.ffn1, M));  // Eq. 21
  const torch::Tensor z2 = fastDropout(F::gelu(applyLinear(*e.ffn2, z1)), p, training, e.generator);
  const torch::Tensor Z = e.ffn_norm(applyLinear(*e.ffn3, z2)) + M;
  const torch::Tensor zf = Z.permute({1, 0, 2}).reshape({s.size(0), 4 * e.c.token_dim});  // per sample
  const torch::Tensor h1 = e.proj_norm1(F::gelu(applyLinear(*e.proj1, zf)));              // Eq. 22
  const torch::Tensor h2 =
      e.proj_norm2(fastDropout(F::gelu(applyLinear(*e.proj2, h1)), p, training, e.generator));
  return applyLinear(*e.proj3, h2);  // Eq. 23
}

torch::Tensor act(ActorImpl& a, const torch::Tensor& x, const torch::Tensor& h_prev, torch::Tensor* h_out) {
  const auto& gru = a.gru;
  const int64_t H = a.hidden;
  torch::Tensor h;
  if (h_prev.defined()) {  // Eq. 24: h_t = GRU(x_t, h_{t-1})
    h = recurrentGru(linear(x, gru->weight_ih, gru->bias_ih), linear(h_prev, gru->weight_hh, gru->bias_hh),
                     h_prev, H);
  } else {  // a zero state: the GRU cell's own parameters, without its W_hh h = 0 product
    const torch::Tensor gates =
        linear(x, gru->weight_ih, foldRecurrentBias(gru->bias_ih, gru->bias_hh, recurrentBiasMask(H)));
    h = zeroStateGru(gates, gru->bias_hh.narrow(0, 2 * H, H), H);
  }
  if (h_out) *h_out = h;
  const torch::Tensor c =
      applyLinear(*a.out, torch::relu(applyLinear(*a.fc2, torch::relu(applyLinear(*a.fc1, h)))));
  return a.tanh_output ? torch::tanh(c) : c;  // Eq. 25
}

torch::Tensor qFinal(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                     torch::Tensor* alpha_out, const ExpertState* state) {
  const torch::Tensor alpha = experts.weights(z);             // [B, N]
  const torch::Tensor q = experts.expertValues(z, c, state);  // [N, B, D]
  if (alpha_out) *alpha_out = alpha;
  return (alpha.t().unsqueeze(2) * q).sum(0);  // Eq. 29
}

torch::Tensor takenQ(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                     const torch::Tensor& d, const ExpertState* state) {
  return qFinal(experts, z, c, nullptr, state).gather(1, d.unsqueeze(1)).squeeze(1);
}

torch::Tensor maskedQ(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                      torch::Tensor* alpha_out, const ExpertState* state) {
  const torch::Tensor alpha = experts.weights(z);
  if (alpha_out) *alpha_out = alpha;
  return (alpha.t().unsqueeze(2) * experts.maskedExpertValues(z, c, state)).sum(0);
}

std::pair<torch::Tensor, torch::Tensor> takenWithParameterGradient(ExpertsImpl& e, const torch::Tensor& z,
                                                                   const torch::Tensor& action,
                                                                   const torch::Tensor& d) {
  // Along the unit tangent e_{d_j}: the gates move by row d_j of W_ih,c, and the chain rule runs
  // through the GRU, the first MLP layer and column d_j of W_2.
  torch::NoGradGuard no_grad;
  const int64_t H = e.c.expert_hidden, P = e.c.action_params;
  const torch::Tensor pick = torch::one_hot(d, P + 1).narrow(1, 0, P).to(action.dtype());  // e_{d_j}
  const torch::Tensor w_c = e.w_ih.narrow(1, e.c.z_dim, P);                                // [N, |c|, 3H]
  const torch::Tensor gi = e.inputGates(z) + batchedMatmul(action * pick, w_c);
  const torch::Tensor t_gi = batchedMatmul(pick, w_c);
  torch::Tensor t_h;
  const torch::Tensor h = zeroStateGru(gi, e.b_hh.narrow(1, 2 * H, H).unsqueeze(1), H, &t_gi, &t_h);
  const torch::Tensor pre1 = batchedMatmul(h, e.w1, e.b1);
  const torch::Tensor t_a1 = batchedMatmul(t_h, e.w1) * (pre1 > 0);
  const torch::Tensor q_i = batchedMatmul(torch::relu(pre1), e.w2, e.b2) + e.perceptionValues(z);
  const torch::Tensor alpha = e.weights(z).t().unsqueeze(2);  // [N, B, 1]
  const torch::Tensor column = d.unsqueeze(1);
  const torch::Tensor q = (alpha * q_i).sum(0).gather(1, column).squeeze(1);
  const torch::Tensor t_q = (alpha * batchedMatmul(t_a1, e.w2)).sum(0).gather(1, column);
  return {q, pick * t_q};
}

std::pair<torch::Tensor, torch::Tensor> takenWithActionGradient(ExpertsImpl& experts, const torch::Tensor& z,
                                                                const torch::Tensor& c,
                                                                const torch::Tensor& d,
                                                                const ExpertState& state) {
  const torch::Tensor leaf = c.detach().requires_grad_(true);
  const torch::Tensor q = takenQ(experts, z, leaf, d, &state);
  const torch::Tensor dq = torch::autograd::grad({q.sum()}, {leaf})[0];
  return {q.detach(), dq};
}

torch::Tensor nextState(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c,
                        const torch::Tensor& h_prev) {
  torch::Tensor h;
  const ExpertState state{h_prev, &h};
  experts.expertValues(z, c, &state);
  return h;
}

}  // namespace auvlab::dhea::reference
