// A fuzz driver for builds without libFuzzer (g++, the sanitizer test build): runs every file of
// the corpus folders given, then -runs=N inputs made from them by seeded random mutations (byte
// flips, replaced, inserted and erased bytes, splices of two inputs). Not coverage-guided, but
// the same target code, under the same sanitizers, and reproducible: -seed=S.
//
// Usage: fuzz_<target> [-runs=N] [-seed=S] [-max_len=L] CORPUS_DIR_OR_FILE...
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

std::string readFile(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

std::string mutate(const std::vector<std::string>& corpus, std::mt19937_64& rng,
                   std::size_t max_len) {
  std::string s = corpus[rng() % corpus.size()];
  const int edits = 1 + static_cast<int>(rng() % 8);
  for (int e = 0; e < edits; ++e) {
    const std::size_t at = s.empty() ? 0 : rng() % s.size();
    switch (rng() % 6) {
      case 0:  // flip a bit
        if (!s.empty())
          s[at] = static_cast<char>(s[at] ^ (1 << (rng() % 8)));
        break;
      case 1:  // replace a byte, often with an interesting one
        if (!s.empty()) {
          static const char interesting[] = {0,   1,      '-',    '.', ',', ':', '\n', 'e',
                                             '9', '\x7f', '\xff', '[', '{', '"', ' '};
          s[at] = rng() % 2 ? static_cast<char>(rng()) : interesting[rng() % sizeof interesting];
        }
        break;
      case 2:  // insert bytes
        s.insert(at, std::string(1 + rng() % 4, static_cast<char>(rng())));
        break;
      case 3:  // erase bytes
        if (!s.empty())
          s.erase(at, 1 + rng() % std::min<std::size_t>(16, s.size() - at));
        break;
      case 4: {  // splice with another input
        const std::string& o = corpus[rng() % corpus.size()];
        if (!o.empty())
          s = s.substr(0, at) + o.substr(rng() % o.size());
        break;
      }
      default:  // truncate
        s.resize(at);
        break;
    }
  }
  if (s.size() > max_len)
    s.resize(max_len);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  long runs = 0;
  std::uint64_t seed = 1;
  std::size_t max_len = 1 << 20;
  std::vector<std::string> corpus;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("-runs=", 0) == 0) {
      runs = std::atol(a.c_str() + 6);
    } else if (a.rfind("-seed=", 0) == 0) {
      seed = std::strtoull(a.c_str() + 6, nullptr, 10);
    } else if (a.rfind("-max_len=", 0) == 0) {
      max_len = std::strtoull(a.c_str() + 9, nullptr, 10);
    } else if (std::filesystem::is_directory(a)) {
      for (const auto& e : std::filesystem::directory_iterator(a))
        corpus.push_back(readFile(e.path()));
    } else if (std::filesystem::is_regular_file(a)) {
      corpus.push_back(readFile(a));
    } else {
      std::fprintf(stderr, "fuzz driver: '%s' is not an option, a corpus folder or a file\n",
                   a.c_str());
      return 2;
    }
  }
  if (corpus.empty()) {
    std::fprintf(stderr, "fuzz driver: no corpus inputs\n");
    return 2;
  }
  for (const std::string& s : corpus)
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  std::mt19937_64 rng(seed);
  for (long r = 0; r < runs; ++r) {
    const std::string s = mutate(corpus, rng, max_len);
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  }
  std::fprintf(stderr, "fuzz driver: %zu corpus inputs and %ld mutations, no finding\n",
               corpus.size(), runs);
  return 0;
}
