// The learners' oneDNN GEMMs (learners/common/dnnl_gemm.h) against LibTorch's own ops: values and the
// gradients of the hand-written backward against autograd through torch::linear / torch::matmul, for
// every layout the networks use. LibTorch and oneDNN on CPU, no mocks.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "dnnl_gemm.h"

using namespace auvlab::learning;

namespace {
/// Leaf copies of `inputs` that record gradients (undefined stays undefined).
std::vector<torch::Tensor> leaves(const std::vector<torch::Tensor>& inputs) {
  std::vector<torch::Tensor> out;
  for (const auto& t : inputs) out.push_back(t.defined() ? t.detach().clone().requires_grad_(true) : t);
  return out;
}

/// f(ours) equals f(reference) in value, and in the gradient of every input for one random upstream.
template <class Ours, class Reference>
void expectSameValueAndGradients(const std::vector<torch::Tensor>& inputs, Ours ours, Reference reference) {
  const auto a = leaves(inputs), b = leaves(inputs);
  const torch::Tensor y = ours(a), y_ref = reference(b);
  ASSERT_EQ(y.sizes(), y_ref.sizes());
  EXPECT_TRUE(torch::allclose(y, y_ref, 1e-5, 1e-5)) << (y - y_ref).abs().max();
  const torch::Tensor upstream = torch::randn(y.sizes());
  (y * upstream).sum().backward();
  (y_ref * upstream).sum().backward();
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].defined()) continue;
    ASSERT_TRUE(a[i].grad().defined()) << "input " << i;
    EXPECT_TRUE(torch::allclose(a[i].grad(), b[i].grad(), 1e-4, 1e-5))
        << "input " << i << ": " << (a[i].grad() - b[i].grad()).abs().max();
  }
}
}  // namespace

TEST(DnnlGemm, LinearEqualsTorchLinearWithAndWithoutBias) {
  torch::manual_seed(1);
  for (const auto& x_shape :
       {std::vector<int64_t>{7, 5}, std::vector<int64_t>{4, 3, 5}, std::vector<int64_t>{1, 5}}) {
    for (const bool with_bias : {true, false}) {
      const torch::Tensor bias = with_bias ? torch::randn({6}) : torch::Tensor();
      expectSameValueAndGradients(
          {torch::randn(x_shape), torch::randn({6, 5}), bias},
          [](const std::vector<torch::Tensor>& v) { return linear(v[0], v[1], v[2]); },
          [](const std::vector<torch::Tensor>& v) { return torch::linear(v[0], v[1], v[2]); });
    }
  }
  // A non-contiguous input (a transpose) is read correctly.
  expectSameValueAndGradients(
      {torch::randn({5, 9}), torch::randn({3, 5}), torch::randn({3})},
      [](const std::vector<torch::Tensor>& v) { return linear(v[0].t(), v[1], v[2]); },
      [](const std::vector<torch::Tensor>& v) { return torch::linear(v[0].t(), v[1], v[2]); });
}

TEST(DnnlGemm, TransposedLayoutsEqualTheTransposedLinear) {
  torch::manual_seed(2);
  // Output held as Y^T [out, rows]; rows from every leading size of x.
  expectSameValueAndGradients(
      {torch::randn({4, 3, 8}), torch::randn({12, 8}), torch::randn({12})},
      [](const std::vector<torch::Tensor>& v) { return linearToColumns(v[0], v[1], v[2]); },
      [](const std::vector<torch::Tensor>& v) {
        return torch::linear(v[0], v[1], v[2]).reshape({-1, 12}).t();
      });
  // Input held as X^T [in, rows].
  expectSameValueAndGradients(
      {torch::randn({8, 10}), torch::randn({6, 8}), torch::randn({6})},
      [](const std::vector<torch::Tensor>& v) { return linearFromColumns(v[0], v[1], v[2]); },
      [](const std::vector<torch::Tensor>& v) { return torch::linear(v[0].t(), v[1], v[2]); });
  // Y^T without a bias.
  expectSameValueAndGradients(
      {torch::randn({8, 10}), torch::randn({6, 8}), torch::Tensor()},
      [](const std::vector<torch::Tensor>& v) { return linearToColumns(v[0].t().contiguous(), v[1], v[2]); },
      [](const std::vector<torch::Tensor>& v) { return torch::linear(v[0].t(), v[1]).t(); });
}

TEST(DnnlGemm, BatchedMatmulEqualsTorchMatmul) {
  torch::manual_seed(3);
  const auto reference = [](const std::vector<torch::Tensor>& v) {
    const torch::Tensor a = v[0].dim() == 2 ? v[0].unsqueeze(0) : v[0];
    const torch::Tensor c = torch::matmul(a, v[1]);
    return v[2].defined() ? c + v[2].unsqueeze(1) : c;
  };
  const auto ours = [](const std::vector<torch::Tensor>& v) { return batchedMatmul(v[0], v[1], v[2]); };
  expectSameValueAndGradients({torch::randn({5, 7, 4}), torch::randn({5, 4, 3}), torch::randn({5, 3})}, ours,
                              reference);
  expectSameValueAndGradients({torch::randn({5, 7, 4}), torch::randn({5, 4, 3}), torch::Tensor()}, ours,
                              reference);
  // A shared left operand [M, K] (its gradient sums over the batch), and a one-column right operand.
  expectSameValueAndGradients({torch::randn({7, 4}), torch::randn({5, 4, 3}), torch::randn({5, 3})}, ours,
                              reference);
  expectSameValueAndGradients({torch::randn({25, 6, 4}), torch::randn({25, 4, 1}), torch::Tensor()}, ours,
                              reference);
  // The right operand as a strided view of a larger parameter (the experts' W_ih,z), read in place.
  expectSameValueAndGradients(
      {torch::randn({7, 4}), torch::randn({5, 6, 9}), torch::randn({5, 9})},
      [](const std::vector<torch::Tensor>& v) { return batchedMatmul(v[0], v[1].narrow(1, 1, 4), v[2]); },
      [&](const std::vector<torch::Tensor>& v) {
        return reference({v[0], v[1].narrow(1, 1, 4), v[2]});
      });
}

TEST(DnnlGemm, InferenceRecordsNothingAndComputesTheSame) {
  torch::manual_seed(4);
  const torch::Tensor x = torch::randn({3, 5}), w = torch::randn({4, 5}, torch::requires_grad()),
                      b = torch::randn({4});
  const torch::Tensor with_grad = linear(x, w, b);
  EXPECT_TRUE(with_grad.requires_grad());
  torch::Tensor inference;
  {
    c10::InferenceMode guard;
    inference = linear(x, w, b);
  }
  EXPECT_FALSE(inference.requires_grad());
  EXPECT_TRUE(torch::equal(inference, with_grad.detach()));
  {
    torch::NoGradGuard guard;
    EXPECT_FALSE(batchedMatmul(x, w.t().unsqueeze(0)).requires_grad());
  }
}

TEST(DnnlGemm, RejectsWhatItCannotCompute) {
  EXPECT_THROW(auvlab::learning::linear(torch::randn({2, 3}, torch::kFloat64), torch::randn({4, 3})),
               c10::Error);
  EXPECT_THROW(auvlab::learning::linear(torch::randn({2, 3}), torch::randn({4, 5})), c10::Error);
  EXPECT_THROW(batchedMatmul(torch::randn({2, 3}), torch::randn({4, 5, 6})), c10::Error);
  EXPECT_THROW(batchedMatmul(torch::randn({3, 2, 5}), torch::randn({4, 5, 6})), c10::Error);
}
