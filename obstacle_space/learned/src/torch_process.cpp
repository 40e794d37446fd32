// The one file of obspace's libraries that touches process-wide state (docs/architecture.md,
// "What the app owns"): glibc's allocator tuning, LibTorch's intra-op thread count and LibTorch's
// global generator. Everything here runs only through a TorchProcess, which only a program
// builds; tests/test_layering greps the libraries for these calls outside this file.

#include <malloc.h>

#include <algorithm>
#include <mutex>

#include <torch/torch.h>

#include <obspace/learned/nn.hpp>

namespace obspace {

TorchProcess::TorchProcess(int threads) : threads_(std::max(1, threads)) {
  static std::once_flag once;
  std::call_once(once, [] {
    // LibTorch's large buffers: keep them in the heap instead of mmap/munmap per allocation
    // (measured 6x faster batched inference, 2.6x faster training; ../shared/DEPENDENCIES.md).
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  });
  applyToThisThread();
}

namespace {
void setThreads(int threads) {
  if (at::get_num_threads() != threads)
    at::set_num_threads(threads);
}
}  // namespace

void TorchProcess::applyToThisThread() const {
  setThreads(threads_);
}

std::function<void()> TorchProcess::workerStart(int threads) {
  return [n = std::max(1, threads)] { setThreads(n); };
}

void TorchProcess::seed(std::uint64_t seed) const {
  torch::manual_seed(seed);
}

}  // namespace obspace
