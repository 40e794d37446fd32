#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/limits.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace obspace {

double physicalMemoryBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long size = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 0.0;
}

void requireMemory(double bytes, const std::string& what) {
  const double have = physicalMemoryBytes();
  if (std::isfinite(bytes) && (have <= 0.0 || bytes <= have))
    return;
  constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;
  char buf[160];
  std::snprintf(buf, sizeof buf,
                " needs about %.3g GiB, more than this machine's %.3g GiB of memory", bytes / kGiB,
                have / kGiB);
  throw InvalidInput(what + buf);
}

}  // namespace obspace
