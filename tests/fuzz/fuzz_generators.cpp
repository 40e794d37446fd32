// Fuzz target: point sets through every generator, with near-degenerate, repeated, huge and tiny
// coordinates. Each input either is refused with InvalidInput or gives a valid obstacle space:
// finite vertices, a positive finite area, every part convex.
//
// Input layout: byte 0 method, bytes 1-2 alpha, byte 3 scale exponent, byte 4 offset exponent,
// byte 5 mode; then points. Mode bit 0 clear: each point is two int16 on a lattice (so repeats and
// collinear sets are common), times 10^(scale) plus an offset of 10^(offset); set: each
// coordinate is a raw double (NaN, infinities, subnormals).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/generator.hpp>
#include <obspace/obstacle_space/samples.hpp>

#ifdef OBSPACE_FUZZ_FULL_MODEL
#include <obspace/learned/nn.hpp>
#endif

namespace {

const std::vector<std::string>& methods() {
  static const std::vector<std::string> m = {
      "gauss", "hotelling", "tolerance", "bb", "ilp", "expert", "optimal", "multi",
#ifdef OBSPACE_FUZZ_FULL_MODEL
      "nn",    "multi-nn",
#endif
  };
  return m;
}

// The smallest grid and fewest frames: the code paths of the defaults at a fuzzing rate.
obspace::MethodOptions config(const std::string& method) {
  obspace::MethodOptions c;
  c.context["family"] = "sensor";  // nn (and multi-nn's base): the shipped sensor model
  if (method == "bb" || method == "ilp" || method == "expert" || method == "optimal")
    c.set("grid", "16");
  if (method == "optimal")
    c.set("frames", "2").set("refine", "0");
  if (method == "expert")
    c.set("frames", "1");
  if (method == "multi")
    c.set("parts", "2").set("base.grid", "16");
  if (method == "multi-nn")
    c.set("parts", "2");
  return c;
}

void check(const obspace::ConvexPolygon& p) {
  if (!(p.area() > 0.0) || !std::isfinite(p.area()) || p.vertices().size() < 3)
    __builtin_trap();
  for (const obspace::Point2& v : p.vertices()) {
    if (!v.allFinite())
      __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace obspace;
  if (size < 6)
    return 0;
#ifdef OBSPACE_FUZZ_FULL_MODEL
  static const std::shared_ptr<GeneratorRegistry> registry = [] {
    auto r = std::make_shared<GeneratorRegistry>();
    registerLearnedGenerators(*r);
    return r;
  }();
#endif
  const std::string& method = methods()[data[0] % methods().size()];
  const double alpha = (static_cast<double>(data[1] | (data[2] << 8)) + 0.5) / 65536.0;
  const double scale = std::pow(10.0, static_cast<int>(data[3] % 25) - 12);
  const double offset = data[4] < 128 ? 0.0 : std::pow(10.0, data[4] % 13);
  const bool raw = (data[5] & 1) != 0;
  data += 6;
  size -= 6;
  const std::size_t bytes_per_point = raw ? 16 : 4;
  const std::size_t n = std::min<std::size_t>(size / bytes_per_point, 160);
  PointMatrix p(static_cast<Eigen::Index>(n), 2);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 2; ++k) {
      if (raw) {
        double v;
        std::memcpy(&v, data + 16 * i + 8 * k, 8);
        p(static_cast<Eigen::Index>(i), k) = v;
      } else {
        std::int16_t v;
        std::memcpy(&v, data + 4 * i + 2 * k, 2);
        p(static_cast<Eigen::Index>(i), k) = offset + scale * v;
      }
    }
  }
  try {
    static std::map<std::string, GeneratorPtr> made;  // nn loads its model once
    if (!made.count(method))
      made[method] = makeGenerator(method, config(method));
    const GeneratorPtr& g = made[method];
    const Samples samples(p);
    const ObstacleSpace space = g->generateSpace(samples, alpha);
    for (const ConvexPolygon& part : space.parts())
      check(part);
    check(g->generate(samples, alpha));
  } catch (const InvalidInput&) {
  }
  return 0;
}
