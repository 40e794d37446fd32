#pragma once
/// \file
/// Output files that are whole or absent: written under a temporary name beside the target and
/// renamed over it when complete, so a run that fails (or a process that is killed) never leaves
/// a file that looks finished.

#include <string>

namespace obspace {

/// Writes `bytes` to `path` through `path`.tmp-<pid> and a rename; throws InvalidInput naming
/// the path when it cannot be written (the temporary file is removed).
void writeFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace obspace
