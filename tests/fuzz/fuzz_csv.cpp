// Fuzz target: the sample CSV reader, then Samples' validation of what it read.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include <obspace/obstacle_space/csv.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/samples.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const obspace::PointMatrix p = obspace::readPointsCsv(in, "fuzz.csv");
    if (p.rows() < 1 || !p.allFinite())
      __builtin_trap();  // the reader's contract: >= 1 row, all finite
    const obspace::Samples s(p);
    if (s.size() != p.rows())
      __builtin_trap();
  } catch (const obspace::InvalidInput&) {
  }
  return 0;
}
