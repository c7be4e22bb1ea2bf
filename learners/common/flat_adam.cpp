#include "flat_adam.h"

#include "checked_save.h"

#include <cmath>
#include <type_traits>

namespace auvlab::learning {

FlatAdam::FlatAdam(FlatParameters& params, double lr, double beta1, double beta2, double eps)
    : params_(params),
      lr_(lr),
      beta1_(beta1),
      beta2_(beta2),
      eps_(eps),
      exp_avg_(torch::zeros_like(params.tensor().detach())),
      exp_avg_sq_(torch::zeros_like(params.tensor().detach())) {}

void FlatAdam::setLeadingLearningRate(int64_t count, double lr) {
  TORCH_CHECK(count >= 0 && count <= params_.tensor().numel(), "FlatAdam: leading count out of range");
  leading_count_ = count;
  leading_lr_ = lr;
}

double FlatAdam::clipScale(const torch::Tensor& grad, double max_norm) {
  // The 2-norm as one pass in 16 float lanes, summed in double (a fixed order: deterministic);
  // at::norm took 27 us for the critic's 0.2 M gradients, a loop a fraction of it.
  const torch::Tensor g = grad.contiguous();
  const float* x = g.data_ptr<float>();
  const int64_t n = g.numel();
  constexpr int64_t kLanes = 16;
  float lanes[kLanes] = {};
  int64_t i = 0;
  for (; i + kLanes <= n; i += kLanes)
    for (int64_t l = 0; l < kLanes; ++l) lanes[l] += x[i + l] * x[i + l];
  double sum = 0.0;
  for (; i < n; ++i) sum += static_cast<double>(x[i]) * x[i];
  for (const float l : lanes) sum += l;
  const double norm = std::sqrt(sum);
  const double coef = max_norm / (norm + 1e-6);
  return coef < 1.0 ? coef : 1.0;
}

void FlatAdam::step(double grad_scale, FlatParameters* target, double tau) {
  torch::NoGradGuard guard;
  ++step_;
  const double bias1 = 1.0 - std::pow(beta1_, static_cast<double>(step_));
  const double bias2 = 1.0 - std::pow(beta2_, static_cast<double>(step_));
  const auto b1 = static_cast<float>(beta1_), b2 = static_cast<float>(beta2_);
  const auto one_b1 = static_cast<float>(1.0 - beta1_), one_b2 = static_cast<float>(1.0 - beta2_);
  const auto inv_sqrt_bias2 = static_cast<float>(1.0 / std::sqrt(bias2));
  const auto step_size = static_cast<float>(lr_ / bias1), eps = static_cast<float>(eps_);
  const auto leading_step_size = static_cast<float>(leading_lr_ / bias1);
  const auto scale = static_cast<float>(grad_scale), t = static_cast<float>(tau);
  torch::Tensor p_t = params_.tensor().detach();
  float* __restrict p = p_t.data_ptr<float>();
  const float* __restrict g = params_.grad().data_ptr<float>();
  float* __restrict m = exp_avg_.data_ptr<float>();
  float* __restrict v = exp_avg_sq_.data_ptr<float>();
  float* __restrict q = target ? target->tensor().detach().data_ptr<float>() : nullptr;
  const int64_t n = p_t.numel();
  // The soft target update in the same pass (one read of p fewer: the step is memory-bound); the two
  // instantiations keep each loop free of a branch, so both vectorize.
  const auto adam = [&](auto with_target, int64_t begin, int64_t end, float size) {
    for (int64_t i = begin; i < end; ++i) {
      const float gi = g[i] * scale;
      m[i] = b1 * m[i] + one_b1 * gi;
      v[i] = b2 * v[i] + one_b2 * gi * gi;
      p[i] -= size * m[i] / (std::sqrt(v[i]) * inv_sqrt_bias2 + eps);
      if constexpr (decltype(with_target)::value) q[i] += t * (p[i] - q[i]);
    }
  };
  if (q) {
    adam(std::true_type{}, 0, leading_count_, leading_step_size);
    adam(std::true_type{}, leading_count_, n, step_size);
  } else {
    adam(std::false_type{}, 0, leading_count_, leading_step_size);
    adam(std::false_type{}, leading_count_, n, step_size);
  }
  // The values changed behind LibTorch's back: bump the version counters, so a graph that saved these
  // tensors refuses to backpropagate through the old values instead of using the new ones silently.
  torch::autograd::impl::bump_version(params_.tensor());
  if (target) torch::autograd::impl::bump_version(target->tensor());
}

void FlatAdam::save(const std::string& path) const {
  torch::serialize::OutputArchive archive;
  archive.write("exp_avg", exp_avg_);
  archive.write("exp_avg_sq", exp_avg_sq_);
  archive.write("step", torch::tensor(static_cast<int64_t>(step_)));
  saveCheckedFile(path, [&](std::ostream& out) { archive.save_to(out); });
}

void FlatAdam::load(const std::string& path) {
  torch::serialize::InputArchive archive;
  archive.load_from(path);
  torch::Tensor m, v, s;
  archive.read("exp_avg", m);
  archive.read("exp_avg_sq", v);
  archive.read("step", s);
  TORCH_CHECK(m.sizes() == exp_avg_.sizes() && v.sizes() == exp_avg_sq_.sizes(), path,
              ": optimizer state of ", m.numel(), " parameters, the network has ", exp_avg_.numel());
  exp_avg_.copy_(m);
  exp_avg_sq_.copy_(v);
  step_ = static_cast<long>(s.item<int64_t>());
}

}  // namespace auvlab::learning
