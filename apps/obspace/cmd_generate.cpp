#include <iomanip>
#include <iostream>

#include "common.hpp"

namespace obspace::cli {

int runGenerate(const GeneratorConfig& config, const std::string& method, double alpha,
                const std::string& input, const std::string& json) {
  requireAlpha(alpha);
  configureTorchRuntime(1);
  const GeneratorPtr generator = makeGenerator(method, config);  // unknown names fail before I/O
  const Samples samples(readPointsCsv(input));
  const ConvexPolygon polygon = generator->generate(samples, alpha);
  if (json != "-") {
    std::cout << std::setprecision(10) << method << " alpha=" << alpha << " area=" << polygon.area()
              << " coverage_of_input=" << polygon.coverage(samples.points()) << '\n';
    for (const Point2& v : polygon.vertices())
      std::cout << v.x() << ',' << v.y() << '\n';
  }
  if (!json.empty())
    writeJson(json, polygonJson(method, alpha, polygon));
  return 0;
}

}  // namespace obspace::cli
