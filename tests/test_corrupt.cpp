// Corrupt model and dataset files (docs/reliability.md): flipped bits, truncation at many
// offsets, a changed magic, absurd lengths and sizes behind a valid checksum, and weights that do
// not fit the header's network. Each is refused with a clear InvalidInput, without a huge
// allocation, a crash or a silently wrong model.

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/files.hpp>

#include "container.hpp"
#include "test_util.hpp"

namespace obspace {
namespace {

namespace fs = std::filesystem;

std::string readBytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

fs::path writeBytes(const std::string& name, const std::string& bytes) {
  const fs::path p =
      fs::temp_directory_path() / ("obspace_corrupt_" + std::to_string(getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p;
}

// The file with its trailing checksum recomputed: what only the structural checks can catch.
std::string resealed(std::string bytes) {
  const std::uint64_t h = fnv1a(std::string_view(bytes).substr(0, bytes.size() - 8));
  std::memcpy(bytes.data() + bytes.size() - 8, &h, 8);
  return bytes;
}

// Offsets of the container's fields: magic 0, version 8, header length 12, header 20.
std::uint64_t headerLength(const std::string& bytes) {
  std::uint64_t n = 0;
  std::memcpy(&n, bytes.data() + 12, 8);
  return n;
}

// The file with its header JSON replaced (lengths and checksum fixed up).
std::string withHeader(const std::string& bytes, const std::string& header) {
  const std::uint64_t n = headerLength(bytes);
  std::string out = bytes.substr(0, 12);
  const std::uint64_t m = header.size();
  out.append(reinterpret_cast<const char*>(&m), 8);
  out += header;
  out += bytes.substr(20 + n);
  return resealed(out);
}

// The file with its header JSON changed by `change`, re-sealed.
std::string editedHeader(const std::string& bytes,
                         const std::function<void(nlohmann::json&)>& change) {
  auto j = nlohmann::json::parse(bytes.substr(20, headerLength(bytes)));
  change(j);
  return withHeader(bytes, j.dump());
}

template <typename Load>
void expectRefused(const std::string& what, const std::string& bytes, Load load,
                   const std::string& needle = "") {
  const fs::path p = writeBytes("file", bytes);
  try {
    load(p);
    ADD_FAILURE() << what << ": loaded";
  } catch (const InvalidInput& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(p.string()), std::string::npos) << what << ": " << m;  // names the file
    if (!needle.empty()) {
      EXPECT_NE(m.find(needle), std::string::npos) << what << ": " << m;
    }
  }
  fs::remove(p);
}

// Bit flips, truncations, magic, version and absurd lengths: for any container file.
template <typename Load>
void expectContainerChecks(const std::string& good, Load load) {
  ASSERT_GT(good.size(), 100u);
  for (std::size_t k = 0; k < 97; ++k) {  // one bit in every part of the file
    std::string b = good;
    const std::size_t at = k * (good.size() - 1) / 96;
    b[at] = static_cast<char>(b[at] ^ (1 << (k % 8)));
    expectRefused("bit flip at " + std::to_string(at), b, load);
  }
  for (std::size_t k = 0; k < 61; ++k) {
    const std::size_t at = k * (good.size() - 1) / 60;
    expectRefused("truncated at " + std::to_string(at), good.substr(0, at), load);
  }
  std::string magic = good;
  magic[0] = 'X';
  expectRefused("magic", magic, load, "not an obspace");
  std::string version = good;
  version[8] = 9;
  expectRefused("version", resealed(version), load, "version 9 is not supported");
  // Absurd lengths behind a valid checksum: refused before anything is allocated.
  for (const std::uint64_t absurd :
       {std::uint64_t{1} << 62, ~std::uint64_t{0}, ~std::uint64_t{0} - 7}) {
    std::string b = good;
    std::memcpy(b.data() + 12, &absurd, 8);
    expectRefused("header length " + std::to_string(absurd), resealed(b), load, "truncated");
    std::string c = good;
    std::memcpy(c.data() + 20 + headerLength(good), &absurd, 8);  // section count
    expectRefused("section count " + std::to_string(absurd), resealed(c), load, "corrupt");
    std::string d = good;
    std::memcpy(d.data() + 28 + headerLength(good), &absurd, 8);  // first section's length
    expectRefused("section length " + std::to_string(absurd), resealed(d), load, "truncated");
  }
}

TEST(Corrupt, ModelFilesAreRefusedCleanly) {
  const std::string good = readBytes(shippedModelPath("sensor", "family"));
  auto load = [](const fs::path& p) { NnModel::load(p); };
  load(writeBytes("good.obsnn", good));  // the untouched file loads
  expectContainerChecks(good, load);
  // A valid container whose header describes a network of gigabytes, or other nonsense.
  auto edit = [&](auto change) { return editedHeader(good, change); };
  expectRefused("d_model 1e9", edit([](auto& j) { j["config"]["d_model"] = 1000000000; }), load,
                "out of range");
  expectRefused("layers 1e6", edit([](auto& j) { j["config"]["layers"] = 1000000; }), load,
                "out of range");
  expectRefused("alpha 1.5", edit([](auto& j) { j["alphas"][0] = 1.5; }), load, "alphas");
  expectRefused("scale -1", edit([](auto& j) { j["scales"][0] = -1.0; }), load, "scales");
  expectRefused("count range", edit([](auto& j) { j["visible_max"] = -3; }), load, "count range");
  expectRefused("not JSON", withHeader(good, "{\"family\": "), load, "corrupt model header");
  // Weights of a 32-wide network under a header that says 64: refused, not a silently wrong net.
  expectRefused("weights of another shape", edit([](auto& j) {
                  j["config"]["d_model"] = 64;
                  j["config"]["feedforward"] = 128;
                }),
                load, "weights");
}

TEST(Corrupt, DatasetFilesAreRefusedCleanly) {
  Dataset d;
  d.family = "sensor";
  d.protocol = "family";
  d.alphas = {0.8, 0.9};
  for (int k = 0; k < 3; ++k) {
    DatasetInstance inst;
    inst.pool = test::gaussian(60, Point2(k, 0), Eigen::Matrix2d::Identity(), k);
    inst.truth = test::gaussian(40, Point2(k, 0), Eigen::Matrix2d::Identity(), 10 + k);
    (k < 2 ? d.train : d.validation).push_back(inst);
  }
  const fs::path p = writeBytes("good.obsds", "");
  saveDataset(p, d);
  const std::string good = readBytes(p);
  auto load = [](const fs::path& f) { loadDataset(f); };
  EXPECT_EQ(loadDataset(p).train.size(), 2u);
  expectContainerChecks(good, load);
  auto edit = [&](auto change) { return editedHeader(good, change); };
  expectRefused("pool rows", edit([](auto& j) { j["train"][0]["pool"] = 61; }), load,
                "does not match");
  // Label counts whose sum wraps around 2^64 must not allocate 2^61 labels.
  expectRefused("label counts", edit([](auto& j) {
                  j["train"][0]["labels"] = {std::uint64_t{1} << 63, std::uint64_t{1} << 63};
                }),
                load, "does not match");
  expectRefused("alphas", edit([](auto& j) { j["alphas"] = {0.9, 0.8}; }), load, "alphas");
  expectRefused("no training", edit([](auto& j) { j["train"] = nlohmann::json::array(); }), load);
}

}  // namespace
}  // namespace obspace
