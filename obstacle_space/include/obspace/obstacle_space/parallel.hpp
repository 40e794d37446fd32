#pragma once
/// \file
/// The one worker-pool utility of obspace: evaluation, dataset building and flights run through it.

#include <functional>

namespace obspace {

/// Worker threads for a request: `requested` if > 0, else the machine's hardware threads (>= 1).
int resolveThreads(int requested);

/// Runs fn(job) for every job in [0, jobs) on up to `threads` threads, the calling thread among
/// them; jobs are handed out in increasing order. When a job throws, no further job starts, the
/// jobs under way finish, and the exception of the lowest-numbered failed job is rethrown to the
/// caller (never std::terminate). Results must not depend on which thread runs a job: write each
/// job's output to its own slot.
void parallelFor(int jobs, int threads, const std::function<void(int)>& fn);

}  // namespace obspace
