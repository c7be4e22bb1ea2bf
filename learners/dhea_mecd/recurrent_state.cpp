#include "recurrent_state.h"

#include <array>

#include "torch_learner.h"

namespace auvlab::dhea {
namespace {

std::vector<float> toFloats(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous();
  return {c.data_ptr<float>(), c.data_ptr<float>() + c.numel()};
}

/// Zero-state GRUs: nothing to keep, nothing to advance.
class ZeroState final : public RecurrentStateStore {
 public:
  int dim() const override { return 0; }
  void reset() override {}
  const torch::Tensor& actor() const override { return none_; }
  const ExpertState* experts() const override { return nullptr; }
  const ExpertState* experts(const ExpertState& /*stored*/) const override { return nullptr; }
  void advance(ExpertsImpl& /*experts*/, const torch::Tensor& /*z*/, const torch::Tensor& /*h_actor*/,
               const HybridAction& /*executed*/) override {}
  std::vector<float> before() const override { return {}; }
  std::vector<float> now() const override { return {}; }
  BatchState batch(const std::vector<float>& /*flat*/, int64_t /*B*/) const override { return {}; }
  BatchState zeros(int64_t /*B*/) const override { return {}; }

 private:
  torch::Tensor none_;
};

/// The experts' h_t [N, 1, H] for the executed action c_t [1, |c|] from h_{t-1} [N, 1, H].
using NextExpertState = torch::Tensor (*)(ExpertsImpl& experts, const torch::Tensor& z,
                                          const torch::Tensor& c_t, const torch::Tensor& h_prev,
                                          int maneuver);

/// With masking, from the executed maneuver's pass (the pass that saw only its parameter).
torch::Tensor maskedNextState(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c_t,
                              const torch::Tensor& h_prev, int maneuver) {
  torch::Tensor h_next;
  const ExpertState state{h_prev, &h_next};
  experts.maskedExpertValues(z, c_t, &state);
  return h_next.select(1, maneuver);
}

/// Without, from the pass over the whole c (written out: ExpertsImpl::nextState).
torch::Tensor wholeActionNextState(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& c_t,
                                   const torch::Tensor& h_prev, int /*maneuver*/) {
  return experts.nextState(z, c_t, h_prev);
}

/// Eq. 24 and 28's recurrent state: h of the actor [1, H_a] and of every expert [N, 1, H], and the flat
/// state before the last action (h_{t-1}), which a transition keeps at its s.
class StoredState final : public RecurrentStateStore {
 public:
  StoredState(const NetworkConfig& c, bool param_masking)
      : actor_hidden_(c.actor_hidden),
        experts_(c.experts),
        expert_hidden_(c.expert_hidden),
        dim_(storedStateDim(c)),
        next_(param_masking ? maskedNextState : wholeActionNextState) {
    reset();
  }
  int dim() const override { return dim_; }
  void reset() override {
    h_actor_ = torch::zeros({1, actor_hidden_});
    h_experts_.in = torch::zeros({experts_, 1, expert_hidden_});
    before_ = now();
  }
  const torch::Tensor& actor() const override { return h_actor_; }
  const ExpertState* experts() const override { return &h_experts_; }
  const ExpertState* experts(const ExpertState& stored) const override { return &stored; }
  void advance(ExpertsImpl& experts, const torch::Tensor& z, const torch::Tensor& h_actor,
               const HybridAction& executed) override {
    // h_t of the actor depends on z_t only; the experts' GRUs read [z_t; c_t], so their h_t is
    // computed for the action executed (after exploration).
    c10::InferenceMode guard;
    std::array<float, kActionParams> c{};
    for (int k = 0; k < kActionParams; ++k)
      c[static_cast<std::size_t>(k)] = static_cast<float>(executed.c[static_cast<std::size_t>(k)]);
    const torch::Tensor c_t = torch::from_blob(c.data(), {1, kActionParams}, torch::kFloat32);
    const torch::Tensor h_next = next_(experts, z, c_t, h_experts_.in, executed.d);
    before_ = now();
    h_actor_ = h_actor.clone();
    h_experts_.in = h_next.clone();
  }
  std::vector<float> before() const override { return before_; }
  std::vector<float> now() const override {
    std::vector<float> v = toFloats(h_actor_), e = toFloats(h_experts_.in);
    v.insert(v.end(), e.begin(), e.end());
    return v;
  }
  BatchState batch(const std::vector<float>& flat, int64_t B) const override {
    const torch::Tensor x = learning::rows(flat, B, dim());
    const int64_t Ha = actor_hidden_, N = experts_, H = expert_hidden_;
    return {x.narrow(1, 0, Ha).contiguous(),
            x.narrow(1, Ha, N * H).reshape({B, N, H}).permute({1, 0, 2}).contiguous()};
  }
  BatchState zeros(int64_t B) const override {
    return batch(std::vector<float>(static_cast<std::size_t>(B * dim())), B);
  }

 private:
  int actor_hidden_, experts_, expert_hidden_;
  int dim_;  // storedStateDim: the flat state's length, one formula for the store and its callers
  NextExpertState next_;
  torch::Tensor h_actor_;
  ExpertState h_experts_;  // `in` is the experts' h, as acting passes it
  std::vector<float> before_;
};

}  // namespace

int storedStateDim(const NetworkConfig& c) {
  return c.stored_state ? c.actor_hidden + c.experts * c.expert_hidden : 0;
}

std::unique_ptr<RecurrentStateStore> makeStateStore(const NetworkConfig& c, bool param_masking) {
  if (c.stored_state) return std::make_unique<StoredState>(c, param_masking);
  return std::make_unique<ZeroState>();
}

}  // namespace auvlab::dhea
