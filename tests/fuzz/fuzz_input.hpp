#pragma once
// What the fuzz targets share: turning fuzz bytes into the inputs of obspace's parsers.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include <obspace/obstacle_space/files.hpp>

#include "container.hpp"

namespace obspace::fuzz {

/// The bytes of a container file. An odd first byte means "give it a valid checksum": the rest is
/// taken as the file and its last 8 bytes are replaced by the FNV-1a of what precedes them, so
/// the fuzzer reaches the header and section parsers behind the checksum (random bytes would
/// never pass it). An even first byte passes the rest through unchanged.
inline std::string containerBytes(const std::uint8_t* data, std::size_t size) {
  if (size == 0)
    return {};
  std::string file(reinterpret_cast<const char*>(data + 1), size - 1);
  if ((data[0] & 1) != 0 && file.size() >= 8) {
    const std::uint64_t h = fnv1a(std::string_view(file).substr(0, file.size() - 8));
    std::memcpy(file.data() + file.size() - 8, &h, 8);
  }
  return file;
}

}  // namespace obspace::fuzz
