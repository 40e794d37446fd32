#pragma once
// Internal: a dataset file's container and its parser (torch-free; fuzzed by tests/fuzz).

#include <string>

#include <obspace/learned/nn.hpp>

#include "container.hpp"

namespace obspace::detail {

inline constexpr char kDatasetMagic[8] = {'O', 'B', 'S', 'P', 'D', 'S', 'E', 'T'};
inline constexpr std::uint32_t kDatasetVersion = 1;

/// The dataset a verified container holds; throws InvalidInput naming `where` when its header is
/// malformed or does not match its sections.
Dataset datasetFrom(const Container& c, const std::string& where);

}  // namespace obspace::detail
