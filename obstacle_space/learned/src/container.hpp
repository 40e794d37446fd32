#pragma once
// Internal: the checksummed binary container of dataset and model files.
//
// Layout: 8-byte magic, u32 version, u64 header length, header (JSON text), u64 section count,
// per section u64 length and bytes, then u64 FNV-1a 64 of everything before it. Integers and
// doubles are little-endian (the machines obspace targets).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace obspace::detail {

struct Container {
  std::string header;                 ///< JSON text
  std::vector<std::string> sections;  ///< raw bytes
  std::uint64_t file_fnv1a64 = 0;     ///< FNV-1a 64 of the whole file (set by the readers)
};

/// The file's bytes (what writeContainer writes).
std::string containerBytes(const char magic[8], std::uint32_t version, const Container& c);
void writeContainer(const std::filesystem::path& path, const char magic[8], std::uint32_t version,
                    const Container& c);
/// Reads and verifies a container; throws InvalidInput naming the file and what is wrong
/// (missing, not this kind of file, unsupported version, truncated, checksum mismatch).
Container readContainer(const std::filesystem::path& path, const char magic[8],
                        std::uint32_t version, const char* what);
/// The same on a file's bytes; `name` names it in messages. Every length is checked against the
/// bytes left before anything is allocated.
Container parseContainer(const std::string& data, const char magic[8], std::uint32_t version,
                         const char* what, const std::string& name);

}  // namespace obspace::detail
