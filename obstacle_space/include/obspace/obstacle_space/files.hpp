#pragma once
/// \file
/// Output files that are whole or absent: written under a temporary name beside the target and
/// renamed over it when complete, so a run that fails (or a process that is killed) never leaves
/// a file that looks finished.

#include <cstdint>
#include <string>
#include <string_view>

namespace obspace {

/// FNV-1a 64 of bytes (continuing from `h`): the checksum of obspace's model, dataset and shard
/// checkpoint files and of the model recorded in a manifest.
std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h = 0xcbf29ce484222325ULL);

/// Writes `bytes` to `path` through `path`.tmp-<pid> and a rename; throws InvalidInput naming
/// the path when it cannot be written (the temporary file is removed).
void writeFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace obspace
