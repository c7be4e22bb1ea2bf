#include "caching_cpu_allocator.h"

#include <c10/core/CPUAllocator.h>
#include <dlfcn.h>

#include <array>
#include <cstdlib>
#include <mutex>
#include <new>
#include <vector>

namespace auvlab::learning {
namespace {

constexpr std::size_t kAlignment = 64;  // LibTorch's own CPU alignment (c10::gAlignment)
constexpr int kClasses = 48;            // blocks of 2^6 ... 2^53 bytes

/// Block layout: a kAlignment-byte header holding the size class, then the data the tensor sees.
int classOf(std::size_t nbytes) {
  int c = 6;
  while ((std::size_t{1} << c) < nbytes) ++c;
  return c;
}

class CachingCpuAllocator final : public c10::Allocator {
 public:
  c10::DataPtr allocate(std::size_t nbytes) const override {
    const c10::Device cpu(c10::DeviceType::CPU);
    if (nbytes == 0) return {nullptr, nullptr, &release, cpu};
    void* data = take(classOf(nbytes));
    return {data, data, &release, cpu};
  }
  c10::DeleterFnPtr raw_deleter() const override { return &release; }

  static CachingCpuAllocator& instance() {
    static auto* allocator = new CachingCpuAllocator();  // never destroyed: blocks outlive static teardown
    return *allocator;
  }

 private:
  void* take(int size_class) const {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto& free = free_[static_cast<std::size_t>(size_class)];
      if (!free.empty()) {
        void* data = free.back();
        free.pop_back();
        return data;
      }
    }
    void* block = std::aligned_alloc(kAlignment, kAlignment + (std::size_t{1} << size_class));
    if (!block) throw std::bad_alloc();
    *static_cast<int*>(block) = size_class;
    return static_cast<char*>(block) + kAlignment;
  }
  static void release(void* data) {
    if (!data) return;
    const int size_class = *reinterpret_cast<int*>(static_cast<char*>(data) - kAlignment);
    CachingCpuAllocator& self = instance();
    std::lock_guard<std::mutex> lock(self.mutex_);
    self.free_[static_cast<std::size_t>(size_class)].push_back(data);
  }

  mutable std::mutex mutex_;
  mutable std::array<std::vector<void*>, kClasses> free_;
};

}  // namespace

void useCachingCpuAllocator() {
  static std::once_flag once;
  std::call_once(once, [] {
    Dl_info self{};  // pin this code: LibTorch may free a cached block after a plugin would be unloaded
    if (dladdr(reinterpret_cast<void*>(&useCachingCpuAllocator), &self) && self.dli_fname)
      dlopen(self.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
    c10::SetCPUAllocator(&CachingCpuAllocator::instance(), /*priority=*/1);
  });
}

}  // namespace auvlab::learning
