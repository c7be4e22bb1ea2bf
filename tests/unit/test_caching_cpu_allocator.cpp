// The caching CPU allocator (learners/common/caching_cpu_allocator.h) behind LibTorch: a freed
// block is handed out again for a tensor of its size class, and tensors behave as before on reused,
// dirty blocks. LibTorch on CPU, no mocks.
#include <c10/core/CPUAllocator.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <thread>
#include <vector>

#include "caching_cpu_allocator.h"

using namespace auvlab;

TEST(CachingCpuAllocator, AFreedBlockServesTheNextTensorOfItsSizeClass) {
  learning::useCachingCpuAllocator();
  learning::useCachingCpuAllocator();  // idempotent
  const c10::Allocator* installed = c10::GetCPUAllocator();
  void* first = nullptr;
  {
    const torch::Tensor t = torch::full({1000}, 7.0f);
    first = t.data_ptr();
  }
  const torch::Tensor again = torch::empty({900});  // 3,600 bytes: the same 4 KiB class
  EXPECT_EQ(again.data_ptr(), first);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(again.data_ptr()) % 64, 0u) << "LibTorch's alignment";
  EXPECT_EQ(c10::GetCPUAllocator(), installed);
  // A reused block holds the old values: what a tensor's constructor writes must still be all there is.
  EXPECT_TRUE(torch::zeros({900}).eq(0).all().item<bool>());
  const torch::Tensor big = torch::empty({2000});  // another class: a block of its own
  EXPECT_NE(big.data_ptr(), again.data_ptr());
  EXPECT_EQ(torch::empty({0}).numel(), 0);
}

TEST(CachingCpuAllocator, TensorsMadeAndFreedOnSeveralThreadsKeepTheirValues) {
  learning::useCachingCpuAllocator();
  std::vector<std::thread> threads;
  std::vector<int> ok(4, 0);  // one int per thread (a vector<bool> packs them into shared words)
  for (int k = 0; k < 4; ++k)
    threads.emplace_back([k, &ok] {
      bool all = true;
      for (int i = 0; i < 2000; ++i) {
        const torch::Tensor a = torch::full({64 + i % 300}, static_cast<float>(k + i));
        const torch::Tensor b = a * 2.0;
        all = all && b.eq(2.0f * static_cast<float>(k + i)).all().item<bool>();
      }
      ok[static_cast<std::size_t>(k)] = all ? 1 : 0;
    });
  for (auto& t : threads) t.join();
  for (int k = 0; k < 4; ++k) EXPECT_EQ(ok[static_cast<std::size_t>(k)], 1) << "thread " << k;
}
