// The one-pass Adam on flat parameters (learners/common/flat_adam.h) against torch::optim::Adam with
// clip_grad_norm_ and a soft target lerp_, and its state round trip. LibTorch on CPU, no mocks.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <unistd.h>
#include <filesystem>

#include "flat_adam.h"

using namespace auvlab::learning;

namespace {
/// Two parameter tensors of a made-up network, values from `seed`.
std::vector<torch::Tensor> parameters(int seed) {
  torch::manual_seed(static_cast<uint64_t>(seed));
  return {torch::randn({7, 5}).requires_grad_(true), torch::randn({5}).requires_grad_(true)};
}
/// A loss whose gradient changes from step to step (so the moments matter).
torch::Tensor loss(const std::vector<torch::Tensor>& p, int step) {
  const torch::Tensor x = torch::full({3, 7}, 0.1 * (step + 1));
  return (torch::matmul(x, p[0]) + p[1]).pow(2).sum() + p[0].abs().sum();
}
}  // namespace

TEST(FlatAdam, StepsAsTorchAdamWithClippingAndSoftTargets) {
  std::vector<torch::Tensor> ours = parameters(1), reference = parameters(1);
  std::vector<torch::Tensor> target_params = parameters(2), target_reference = parameters(2);
  FlatParameters flat(ours), flat_target(target_params);
  FlatAdam adam(flat, 1e-2);
  torch::optim::Adam torch_adam(reference, torch::optim::AdamOptions(1e-2));
  const double max_norm = 1.0, tau = 0.05;
  for (int step = 0; step < 30; ++step) {
    flat.zeroGrad();
    loss(ours, step).backward();
    adam.step(FlatAdam::clipScale(flat.grad(), max_norm), &flat_target, tau);

    torch_adam.zero_grad();
    loss(reference, step).backward();
    torch::nn::utils::clip_grad_norm_(reference, max_norm);
    torch_adam.step();
    torch::NoGradGuard guard;
    for (std::size_t i = 0; i < reference.size(); ++i) target_reference[i].lerp_(reference[i], tau);
  }
  EXPECT_EQ(adam.steps(), 30);
  for (std::size_t i = 0; i < ours.size(); ++i) {
    EXPECT_TRUE(torch::allclose(ours[i], reference[i], 1e-5, 1e-6)) << (ours[i] - reference[i]).abs().max();
    EXPECT_TRUE(torch::allclose(target_params[i], target_reference[i], 1e-5, 1e-6));
    EXPECT_FALSE(torch::allclose(ours[i], parameters(1)[i], 1e-3, 1e-3)) << "the parameters did not move";
  }
  // The clipping factor is clip_grad_norm_'s.
  EXPECT_DOUBLE_EQ(FlatAdam::clipScale(torch::full({4}, 3.0), 1.0), 1.0 / (6.0 + 1e-6));
  EXPECT_EQ(FlatAdam::clipScale(torch::full({4}, 0.1), 1.0), 1.0);
}

TEST(FlatAdam, LeadingElementsStepWithTheirOwnLearningRate) {
  // Two parameter groups as torch::optim::Adam has them: the first tensor at lr 1e-4, the rest at 1e-2.
  std::vector<torch::Tensor> ours = parameters(4), reference = parameters(4);
  FlatParameters flat(ours);
  FlatAdam adam(flat, 1e-2);
  adam.setLeadingLearningRate(ours[0].numel(), 1e-4);
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(std::vector<torch::Tensor>{reference[0]},
                      std::make_unique<torch::optim::AdamOptions>(1e-4));
  groups.emplace_back(std::vector<torch::Tensor>{reference[1]},
                      std::make_unique<torch::optim::AdamOptions>(1e-2));
  torch::optim::Adam torch_adam(std::move(groups), torch::optim::AdamOptions(1e-2));
  for (int step = 0; step < 20; ++step) {
    flat.zeroGrad();
    loss(ours, step).backward();
    adam.step();
    torch_adam.zero_grad();
    loss(reference, step).backward();
    torch_adam.step();
  }
  for (std::size_t i = 0; i < ours.size(); ++i)
    EXPECT_TRUE(torch::allclose(ours[i], reference[i], 1e-5, 1e-6)) << (ours[i] - reference[i]).abs().max();
  // Learning rate 0 freezes the leading elements; the others still move.
  std::vector<torch::Tensor> frozen = parameters(4);
  FlatParameters flat_frozen(frozen);
  FlatAdam frozen_adam(flat_frozen, 1e-2);
  frozen_adam.setLeadingLearningRate(frozen[0].numel(), 0.0);
  flat_frozen.zeroGrad();
  loss(frozen, 0).backward();
  frozen_adam.step();
  EXPECT_TRUE(torch::equal(frozen[0], parameters(4)[0]));
  EXPECT_FALSE(torch::equal(frozen[1], parameters(4)[1]));
}

TEST(FlatAdam, SavedStateContinuesBitForBit) {
  const auto path =
      std::filesystem::temp_directory_path() / ("auvlab-adam-" + std::to_string(::getpid()) + ".pt");
  std::vector<torch::Tensor> a = parameters(3), b = parameters(3);
  FlatParameters flat_a(a), flat_b(b);
  FlatAdam adam_a(flat_a, 1e-2), adam_b(flat_b, 1e-2);
  for (int step = 0; step < 5; ++step) {
    flat_a.zeroGrad();
    loss(a, step).backward();
    adam_a.step();
  }
  adam_a.save(path.string());
  for (int step = 0; step < 5; ++step) {  // b catches up through its own steps, then takes a's moments
    flat_b.zeroGrad();
    loss(b, step).backward();
    adam_b.step(0.5);  // deliberately different moments
  }
  {
    torch::NoGradGuard guard;
    flat_b.tensor().detach().copy_(flat_a.tensor().detach());
  }
  adam_b.load(path.string());
  EXPECT_EQ(adam_b.steps(), 5);
  for (int step = 5; step < 10; ++step) {
    for (auto* pair : {&flat_a, &flat_b}) pair->zeroGrad();
    loss(a, step).backward();
    loss(b, step).backward();
    adam_a.step();
    adam_b.step();
  }
  EXPECT_TRUE(torch::equal(flat_a.tensor(), flat_b.tensor()));
  std::filesystem::remove(path);
}
