// Fuzz target: the model file loader. The clang/libFuzzer build checks the container and the
// header (LibTorch's headers do not compile with clang 14 in C++20: docs/reliability.md); the g++
// build (OBSPACE_FUZZ_FULL_MODEL) loads the whole model, weights included, and runs it once.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <obspace/obstacle_space/error.hpp>

#include "fuzz_input.hpp"
#include "model_file.hpp"

#ifdef OBSPACE_FUZZ_FULL_MODEL
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/samples.hpp>
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace obspace;
  const std::string bytes = fuzz::containerBytes(data, size);
  try {
    const detail::Container c =
        detail::parseContainer(bytes, detail::kModelMagic, detail::kModelVersion, "model", "fuzz");
    const detail::ModelState s = detail::parseModelHeader(c, "fuzz");
    if (s.alphas.empty() || s.alphas.size() != s.scales.size())
      __builtin_trap();
  } catch (const InvalidInput&) {
    return 0;
  }
#ifdef OBSPACE_FUZZ_FULL_MODEL
  // A header that parses: the weights too, through the real loader, and one forward pass.
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("obspace_fuzz_model_" + std::to_string(getpid()) + ".obsnn");
  std::ofstream(path, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  try {
    const auto model = NnModel::load(path);
    const auto [lo, hi] = model->acceptedCounts();
    const int n = hi > 0 ? lo : 100;
    PointMatrix p(n, 2);
    for (int i = 0; i < n; ++i)
      p.row(i) << std::cos(0.7 * i) * (1.0 + 0.01 * i), std::sin(1.3 * i);
    const Samples samples(p);
    const auto polys = model->generate({&samples}, {model->alphas().front()}, true, nullptr);
    if (polys.size() != 1 || !(polys.front().area() >= 0.0))
      __builtin_trap();
  } catch (const InvalidInput&) {
  }
  std::filesystem::remove(path);
#endif
  return 0;
}
