#include "flat_adam.h"

#include "checked_save.h"
#include "vector_clones.h"

#include <cmath>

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

namespace {
constexpr int64_t kLanes = 16;
/// Adds x[i + l]^2 to lanes[l] for every whole group of kLanes elements; returns the elements covered.
AUVLAB_VECTOR_CLONES int64_t squaresInLanes(const float* __restrict x, int64_t n, float* __restrict lanes) {
  int64_t i = 0;
  for (; i + kLanes <= n; i += kLanes)
    for (int64_t l = 0; l < kLanes; ++l) lanes[l] += x[i + l] * x[i + l];
  return i;
}
}  // namespace

double FlatAdam::clipScale(const torch::Tensor& grad, double max_norm) {
  // The 2-norm as one pass in 16 float lanes, summed in double (a fixed order: deterministic);
  // at::norm took 27 us for the critic's 0.2 M gradients, a loop a fraction of it.
  const torch::Tensor g = grad.contiguous();
  const float* x = g.data_ptr<float>();
  const int64_t n = g.numel();
  float lanes[kLanes] = {};
  const int64_t i = squaresInLanes(x, n, lanes);
  double sum = 0.0;
  for (int64_t j = i; j < n; ++j) sum += static_cast<double>(x[j]) * x[j];
  for (const float l : lanes) sum += l;
  const double norm = std::sqrt(sum);
  const double coef = max_norm / (norm + 1e-6);
  return coef < 1.0 ? coef : 1.0;
}

namespace {
/// The constants of one Adam step.
struct AdamStep {
  float b1, b2, one_b1, one_b2, inv_sqrt_bias2, eps, scale, tau;
};

/// Adam on elements [begin, end) with step size `size`, then (unless q is null) the soft target
/// update of q. One loop per case keeps each free of a branch, so both vectorize.
AUVLAB_VECTOR_CLONES void adamRange(const AdamStep& k, float size, int64_t begin, int64_t end,
                                    float* __restrict p, const float* __restrict g, float* __restrict m,
                                    float* __restrict v, float* __restrict q) {
  const float b1 = k.b1, b2 = k.b2, one_b1 = k.one_b1, one_b2 = k.one_b2, inv = k.inv_sqrt_bias2, eps = k.eps,
              scale = k.scale, t = k.tau;
  if (q) {
    for (int64_t i = begin; i < end; ++i) {
      const float gi = g[i] * scale;
      m[i] = b1 * m[i] + one_b1 * gi;
      v[i] = b2 * v[i] + one_b2 * gi * gi;
      p[i] -= size * m[i] / (std::sqrt(v[i]) * inv + eps);
      q[i] += t * (p[i] - q[i]);
    }
    return;
  }
  for (int64_t i = begin; i < end; ++i) {
    const float gi = g[i] * scale;
    m[i] = b1 * m[i] + one_b1 * gi;
    v[i] = b2 * v[i] + one_b2 * gi * gi;
    p[i] -= size * m[i] / (std::sqrt(v[i]) * inv + eps);
  }
}
}  // namespace

void FlatAdam::step(double grad_scale, FlatParameters* target, double tau) {
  torch::NoGradGuard guard;
  ++step_;
  const double bias1 = 1.0 - std::pow(beta1_, static_cast<double>(step_));
  const double bias2 = 1.0 - std::pow(beta2_, static_cast<double>(step_));
  const AdamStep k{static_cast<float>(beta1_),
                   static_cast<float>(beta2_),
                   static_cast<float>(1.0 - beta1_),
                   static_cast<float>(1.0 - beta2_),
                   static_cast<float>(1.0 / std::sqrt(bias2)),
                   static_cast<float>(eps_),
                   static_cast<float>(grad_scale),
                   static_cast<float>(tau)};
  const auto step_size = static_cast<float>(lr_ / bias1);
  const auto leading_step_size = static_cast<float>(leading_lr_ / bias1);
  torch::Tensor p_t = params_.tensor().detach();
  float* p = p_t.data_ptr<float>();
  const float* g = params_.grad().data_ptr<float>();
  float* m = exp_avg_.data_ptr<float>();
  float* v = exp_avg_sq_.data_ptr<float>();
  // The soft target update in the same pass (one read of p fewer: the step is memory-bound).
  float* q = target ? target->tensor().detach().data_ptr<float>() : nullptr;
  const int64_t n = p_t.numel();
  adamRange(k, leading_step_size, 0, leading_count_, p, g, m, v, q);
  adamRange(k, step_size, leading_count_, n, p, g, m, v, q);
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
