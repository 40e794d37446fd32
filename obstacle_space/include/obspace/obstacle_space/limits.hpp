#pragma once
/// \file
/// Memory bounds checked at the edge: options that scale memory (tasks, truth and pool sizes,
/// grids, dataset sizes, episodes) are refused before anything is allocated when the request
/// cannot fit in this machine's memory (docs/reliability.md).

#include <string>

namespace obspace {

/// Physical memory of this machine in bytes (sysconf); 0 when it cannot be read.
double physicalMemoryBytes();

/// Throws InvalidInput when `bytes`, an estimate of what a request allocates, exceeds the
/// machine's physical memory, with a message naming `what` and both sizes in GiB. NaN and
/// infinite estimates are refused too.
void requireMemory(double bytes, const std::string& what);

}  // namespace obspace
