#include <obspace/obstacle_space/parallel.hpp>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace obspace {

int resolveThreads(int requested) {
  if (requested > 0)
    return requested;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void parallelFor(int jobs, const Workers& workers, const std::function<void(int)>& fn) {
  if (jobs <= 0)
    return;
  std::atomic<int> next{0};
  std::mutex mutex;
  int failed_job = jobs;  // lowest job that threw
  std::exception_ptr error;
  auto worker = [&]() {
    for (int j; (j = next.fetch_add(1)) < jobs;) {
      try {
        fn(j);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (j < failed_job) {
          failed_job = j;
          error = std::current_exception();
        }
        next = jobs;
      }
    }
  };
  // A worker thread runs the program's start function first; if it throws, the thread takes no job
  // and its exception is reported as job -1's (before any job's).
  auto started = [&]() {
    try {
      if (workers.start)
        workers.start();
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (failed_job >= 0) {
        failed_job = -1;
        error = std::current_exception();
      }
      next = jobs;
      return;
    }
    worker();
  };
  const int n = std::clamp(workers.threads, 1, jobs);
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(n - 1));
  try {
    for (int t = 1; t < n; ++t)
      pool.emplace_back(started);
  } catch (...) {
    // No more threads to be had: run with those started (the calling thread at least).
  }
  worker();
  for (std::thread& t : pool)
    t.join();
  if (error)
    std::rethrow_exception(error);
}

}  // namespace obspace
