#pragma once
// Internal: what a model file holds besides its weights, and its header's JSON. Torch-free, so the
// header parser is fuzzed by the clang/libFuzzer build (which cannot compile LibTorch 1.13's
// headers in C++20: docs/reliability.md).

#include <optional>
#include <string>
#include <vector>

#include <obspace/learned/nn.hpp>

#include "container.hpp"

namespace obspace::detail {

inline constexpr char kModelMagic[8] = {'O', 'B', 'S', 'P', 'N', 'N', 'E', 'T'};
inline constexpr std::uint32_t kModelVersion = 1;

/// With `fixed` given, every set is normalised with that one min and range (a model of one known
/// obstacle), else each with its own.
struct Normalizer {
  Point2 lo, span;
};

struct ModelState {
  NnConfig config;
  std::string family, protocol, manifest = "{}";
  std::vector<double> alphas, scales;
  std::optional<Normalizer> fixed;       ///< normalisation: fixed (known obstacle) or per set
  int visible_min = 0, visible_max = 0;  ///< accepted sample counts (0: any)
  FitRecord fit;                         ///< in-sample coverage on its family (may be empty)
  std::uint64_t checksum = 0;            ///< FNV-1a 64 of the file (0: not loaded from one)
  std::string file_name;                 ///< the file's name ("" : made in memory)
};

/// Throws InvalidInput (naming `where`) unless the record is empty or well formed.
void checkFit(const FitRecord& fit, const std::string& where);

/// Throws InvalidInput for sizes or modes the network cannot be built with, including sizes too
/// large to be a model of this kind (a corrupt header must not allocate gigabytes).
void checkConfig(const NnConfig& c);

std::string modelHeaderJson(const ModelState& s);
/// Parses and validates a model file's header and section count; throws InvalidInput naming
/// `where` for anything malformed, out of range or inconsistent.
ModelState parseModelHeader(const Container& c, const std::string& where);

}  // namespace obspace::detail
