// Fuzz target: the scene loader on YAML text (parseScene: every key, range and cross-check; the
// family instances are not built, as that is the same for every text).
#include <cstddef>
#include <cstdint>
#include <string>

#include <obspace/experiments/scene.hpp>
#include <obspace/obstacle_space/error.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const obspace::experiments::Scene s = obspace::experiments::parseScene(
        std::string(reinterpret_cast<const char*>(data), size), "/nonexistent/fuzz.yaml");
    if (s.obstacles.empty() || !(s.alpha > 0.0 && s.alpha < 1.0))
      __builtin_trap();
  } catch (const obspace::InvalidInput&) {
  }
  return 0;
}
