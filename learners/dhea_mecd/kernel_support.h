#pragma once
// What the written-out kernels of the DHEA networks (fused_encoder.cpp, fused_experts.cpp, fused_actor.cpp)
// share: raw access to contiguous float32 tensors, dense layers on raw rows, and the parameters'
// gradients as one backward pass writes them.
//
// Thread safety: a Gradients belongs to one backward pass.

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "dnnl_gemm.h"
#include "kernel_weights.h"

namespace auvlab::dhea::kernels {

// The names every written-out kernel's file uses (`using namespace kernels;` in its anonymous namespace).
using torch::Tensor;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

inline float* data(const torch::Tensor& t) {
  return t.data_ptr<float>();
}

// ---- dense layers: Y [rows, out] = X W^T + b, W [out, in] in torch's layout (contiguous), b `out`
// floats, X [rows, in] read with row stride ldx ----

inline void denseInto(const float* x, int64_t ldx, int64_t rows, const torch::Tensor& weight,
                      const float* bias, float* y) {
  const int64_t out = weight.size(0), in = weight.size(1);
  learning::fillRows(y, rows, out, bias);
  learning::sgemm(false, true, rows, out, in, x, ldx, data(weight), in, 1.0f, y, out);
}

inline torch::Tensor dense(const torch::Tensor& x, const torch::Tensor& weight, const float* bias) {
  torch::Tensor y = torch::empty({x.size(0), weight.size(0)});
  denseInto(data(x), x.size(1), x.size(0), weight, bias, data(y));
  return y;
}

/// The backward of a dense layer from dY [rows, out]: adds dY^T X to d_weight and the column sums of dY
/// to d_bias (unless null: a caller that folded the bias adds its own); unless dx is null, dX = dY W
/// into dx, added to it when `accumulate`.
inline void denseBackward(const float* dy, int64_t rows, const float* x, int64_t ldx,
                          const torch::Tensor& weight, float* d_weight, float* d_bias, float* dx,
                          bool accumulate = false) {
  const int64_t out = weight.size(0), in = weight.size(1);
  learning::sgemm(true, false, out, in, rows, dy, out, x, ldx, 1.0f, d_weight, in);
  if (d_bias) learning::addColumnSums(dy, rows, out, d_bias);
  if (dx)
    learning::sgemm(false, false, rows, in, out, dy, out, data(weight), in, accumulate ? 1.0f : 0.0f, dx, in);
}

/// The input that connects a written-out node to its module's parameters in the autograd graph: the
/// first parameter that requires grad (undefined when none does). One input rather than every
/// parameter: Gradients puts the gradients in .grad, so autograd has nothing to route to them, and each
/// input would cost an AccumulateGrad call (89 per update, 84 us in the profiler).
inline torch::Tensor gradientAnchor(const std::vector<torch::Tensor>& params) {
  for (const auto& p : params)
    if (p.requires_grad()) return p;
  return {};
}

/// Where one backward pass adds the parameters' gradients: into each parameter's .grad in place (as
/// AccumulateGrad would add a returned gradient; allocated as zeros when undefined), so the written-out
/// nodes return no gradient for their parameters. The learner's .grad tensors are views of one flat
/// buffer; returning a gradient per parameter cost a tensor and an accumulation each, 89 per update
/// (0.25 ms, docs/dhea-mecd.md). So a parameter's gradient reaches .grad through backward() only,
/// not through torch::autograd::grad(), and a node's backward adds to .grad whichever call runs it:
/// the learner differentiates through these nodes only with backward() (dQ/dc is forward-mode, or, in
/// the settings that need autograd::grad, through the op-by-op forms).
class Gradients {
 public:
  /// The buffer to add `param`'s gradient to; a scratch buffer when it requires none.
  float* of(const torch::Tensor& param) {
    if (!param.requires_grad()) return data(scratch_.emplace_back(torch::zeros(param.sizes())));
    torch::Tensor& grad = param.mutable_grad();
    if (!grad.defined()) grad = torch::zeros(param.sizes());
    TORCH_CHECK(grad.is_contiguous() && grad.scalar_type() == torch::kFloat32,
                "a written-out node needs contiguous float32 gradients");
    return data(grad);
  }
  /// The gradients the node returns for its parameters: none (they are in .grad already).
  static void appendNone(std::size_t count, std::vector<torch::Tensor>& out) {
    out.resize(out.size() + count);
  }

 private:
  std::vector<torch::Tensor> scratch_;
};

// ---- the dense layers above on a Dense's parameters, gradients into a Gradients ----

inline void denseInto(const float* x, int64_t ldx, int64_t rows, const Dense& l, float* y) {
  denseInto(x, ldx, rows, l.weight, data(l.bias), y);
}

inline torch::Tensor dense(const float* x, int64_t ldx, int64_t rows, const Dense& l) {
  torch::Tensor y = torch::empty({rows, l.weight.size(0)});
  denseInto(x, ldx, rows, l, data(y));
  return y;
}

inline torch::Tensor dense(const torch::Tensor& x, const Dense& l) {
  return dense(data(x), x.size(1), x.size(0), l);
}

/// Adds the layer's gradients to g; dX into dx unless null.
inline void denseBackward(const float* dy, int64_t rows, const float* x, int64_t ldx, const Dense& l,
                          Gradients& g, float* dx, bool accumulate = false) {
  denseBackward(dy, rows, x, ldx, l.weight, g.of(l.weight), g.of(l.bias), dx, accumulate);
}

inline void denseBackward(const torch::Tensor& dy, const torch::Tensor& x, const Dense& l, Gradients& g,
                          float* dx, bool accumulate = false) {
  denseBackward(data(dy), dy.size(0), data(x), x.size(1), l, g, dx, accumulate);
}

}  // namespace auvlab::dhea::kernels
