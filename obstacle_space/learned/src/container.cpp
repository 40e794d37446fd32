#include "container.hpp"

#include <obspace/obstacle_space/files.hpp>

#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include <obspace/obstacle_space/error.hpp>

namespace obspace::detail {
namespace {

template <typename T>
void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

}  // namespace

std::string containerBytes(const char magic[8], std::uint32_t version, const Container& c) {
  std::string out(magic, 8);
  put(out, version);
  put(out, static_cast<std::uint64_t>(c.header.size()));
  out += c.header;
  put(out, static_cast<std::uint64_t>(c.sections.size()));
  for (const std::string& s : c.sections) {
    put(out, static_cast<std::uint64_t>(s.size()));
    out += s;
  }
  put(out, fnv1a(out));
  return out;
}

void writeContainer(const std::filesystem::path& path, const char magic[8], std::uint32_t version,
                    const Container& c) {
  writeFileAtomically(path.string(), containerBytes(magic, version, c));
}

Container readContainer(const std::filesystem::path& path, const char magic[8],
                        std::uint32_t version, const char* what) {
  std::ifstream f(path, std::ios::binary);
  if (!f)
    throw InvalidInput(path.string() + ": cannot open " + what + " file");
  const std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return parseContainer(data, magic, version, what, path.string());
}

Container parseContainer(const std::string& data, const char magic[8], std::uint32_t version,
                         const char* what, const std::string& name) {
  const std::string where = name + ": ";
  if (data.size() < 8 || std::memcmp(data.data(), magic, 8) != 0) {
    throw InvalidInput(where + "not an obspace " + what + " file");
  }
  std::size_t at = 8;
  // Every length is checked against the bytes that are left (the trailing checksum excluded)
  // before anything is allocated or copied: no length in a corrupt file can overflow or allocate.
  auto need = [&](std::uint64_t n) {
    if (data.size() < at + 8 || n > data.size() - at - 8)
      throw InvalidInput(where + what + " file is truncated");
  };
  auto get = [&](auto& v) {
    need(sizeof v);
    std::memcpy(&v, data.data() + at, sizeof v);
    at += sizeof v;
  };
  std::uint32_t v = 0;
  get(v);
  if (v != version) {
    throw InvalidInput(where + what + " file version " + std::to_string(v) + " is not supported (" +
                       std::to_string(version) + " is)");
  }
  Container c;
  std::uint64_t len = 0;
  get(len);
  need(len);
  c.header.assign(data, at, len);
  at += len;
  std::uint64_t count = 0;
  get(count);
  if (count > (1u << 24) || count > (data.size() - at) / 8)
    throw InvalidInput(where + what + " file is corrupt (section count)");
  for (std::uint64_t k = 0; k < count; ++k) {
    get(len);
    need(len);
    c.sections.emplace_back(data, at, len);
    at += len;
  }
  if (data.size() != at + 8)
    throw InvalidInput(where + what + " file is corrupt (length)");
  std::uint64_t stored = 0;
  std::memcpy(&stored, data.data() + at, 8);
  if (stored != fnv1a(std::string_view(data).substr(0, at))) {
    throw InvalidInput(where + what + " file is corrupt (checksum mismatch)");
  }
  c.file_fnv1a64 = fnv1a(data);
  return c;
}

}  // namespace obspace::detail
