#pragma once
/// \file
/// The one worker-pool utility of obspace: evaluation, dataset building and flights run through it.

#include <functional>
#include <utility>

namespace obspace {

/// The threads of a parallel stage: how many, and what each worker thread runs before its first
/// job (a program's per-thread settings, Runtime::worker_start; not run on the calling thread,
/// which belongs to the caller). A thread count converts to Workers with no start function.
struct Workers {
  Workers(int count = 1) : threads(count) {}  // NOLINT(google-explicit-constructor)
  Workers(int count, std::function<void()> on_start) : threads(count), start(std::move(on_start)) {}
  int threads = 1;
  std::function<void()> start;
};

/// Worker threads for a request: `requested` if > 0, else the machine's hardware threads (>= 1).
int resolveThreads(int requested);

/// Runs fn(job) for every job in [0, jobs) on up to workers.threads threads, the calling thread
/// among them (each thread it starts runs workers.start first); jobs are handed out in increasing
/// order. When a job throws, no further job starts, the jobs under way finish, and the exception of
/// the lowest-numbered failed job is rethrown to the caller (never std::terminate). Results must
/// not depend on which thread runs a job: write each job's output to its own slot.
void parallelFor(int jobs, const Workers& workers, const std::function<void(int)>& fn);

}  // namespace obspace
