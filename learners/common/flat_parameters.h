#pragma once
// Several modules' parameters as views into one contiguous tensor, and their gradients as views into
// another. The optimizer step, gradient clipping, zeroing and target-network updates then cost a few
// large tensor ops instead of a few ops per parameter tensor: a DHEA-MECD critic has over a hundred
// parameter tensors, and per-tensor Adam plus soft updates took about a third of an update (measured
// with bench/bench_learner). Autograd accumulates into the gradient views in place, because they
// stay defined (zero them with zeroGrad(), never reset them).
//
// Two FlatParameters built from identically structured modules (online and target networks) share
// one layout, so a soft target update is one pass over one buffer (FlatAdam::step does it).
//
// Thread safety: one thread at a time.

#include <torch/torch.h>

#include <vector>

namespace auvlab::learning {

class FlatParameters {
 public:
  FlatParameters() = default;
  explicit FlatParameters(std::vector<torch::Tensor> params) : params_(std::move(params)) {
    int64_t n = 0;
    for (const auto& p : params_) n += p.numel();
    flat_ = torch::zeros({n});
    grad_ = torch::zeros({n});
    rebind();
    flat_.requires_grad_(true);
    flat_.mutable_grad() = grad_;
  }

  /// The one tensor an optimizer steps (its gradient is the flat gradient).
  const torch::Tensor& tensor() const { return flat_; }
  const torch::Tensor& grad() const { return grad_; }
  void zeroGrad() { grad_.zero_(); }

  /// Points every parameter (and its gradient) at its slice again, keeping the current values. Call
  /// after anything that replaced a parameter's storage, such as Module::load().
  void rebind() {
    torch::NoGradGuard guard;
    int64_t offset = 0;
    for (auto& p : params_) {
      const int64_t n = p.numel();
      torch::Tensor slice = flat_.detach().narrow(0, offset, n);
      slice.copy_(p.detach().reshape({n}));
      p.set_data(slice.view(p.sizes()));
      p.mutable_grad() = grad_.narrow(0, offset, n).view(p.sizes());
      offset += n;
    }
  }

  void copyFrom(const FlatParameters& other) {
    torch::NoGradGuard guard;
    flat_.detach().copy_(other.flat_.detach());
  }

 private:
  std::vector<torch::Tensor> params_;
  torch::Tensor flat_, grad_;
};

}  // namespace auvlab::learning
