// Fuzz target: the dataset file loader (container, checksum, header, sections).
#include <cstddef>
#include <cstdint>

#include <obspace/obstacle_space/error.hpp>

#include "dataset_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace obspace;
  try {
    const detail::Container c =
        detail::parseContainer(fuzz::containerBytes(data, size), detail::kDatasetMagic,
                               detail::kDatasetVersion, "dataset", "fuzz.obsds");
    const Dataset d = detail::datasetFrom(c, "fuzz.obsds");
    for (const auto* set : {&d.train, &d.validation}) {
      for (const DatasetInstance& inst : *set) {
        if (inst.pool.rows() < 1 || (set == &d.validation && inst.truth.rows() < 1) ||
            !inst.pool.allFinite() || !inst.truth.allFinite())
          __builtin_trap();  // the loader's contract
      }
    }
  } catch (const InvalidInput&) {
  }
  return 0;
}
