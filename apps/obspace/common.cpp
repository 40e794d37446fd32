#include "common.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

namespace obspace::cli {

void addGeneratorOptions(CLI::App& app, GeneratorConfig& config) {
  app.add_option("--grid", config.kde.grid_size, "KDE grid cells per axis")
      ->capture_default_str()
      ->check(CLI::Range(16, 2048));
  app.add_option("--bandwidth-scale", config.kde.bandwidth_scale,
                 "factor on Scott's bandwidth n^(-1/6)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--ilp-frames", config.ilp_frames, "frames searched by ilp")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--optimal-frames", config.optimal_frames, "frames of optimal's coarse pass")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--optimal-refine", config.optimal_refine,
                 "frames optimal refines on the full grid (0: exhaustive over all frames)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  app.add_option("--expert-frames", config.expert_frames, "frames tried by expert")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--expert-tolerance", config.expert_tolerance,
                 "expert: allowed coverage above alpha")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.5));
}

nlohmann::json polygonJson(const std::string& method, double alpha, const ConvexPolygon& polygon) {
  nlohmann::json vertices = nlohmann::json::array();
  for (const Point2& v : polygon.vertices())
    vertices.push_back({v.x(), v.y()});
  return {{"method", method}, {"alpha", alpha}, {"vertices", vertices}, {"area", polygon.area()}};
}

void writeJson(const std::string& path, const nlohmann::json& json) {
  if (path == "-") {
    std::cout << json.dump(2) << '\n';
    return;
  }
  std::ofstream out(path);
  if (!out)
    throw InvalidInput(path + ": cannot be opened for writing");
  out << json.dump(2) << '\n';
  if (!out)
    throw InvalidInput(path + ": write failed");
}

std::vector<double> parseAlphas(const std::string& list) {
  std::vector<double> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double a = 0.0;
    try {
      a = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw InvalidInput("alpha '" + item + "' is not a number");
    requireAlpha(a);
    out.push_back(a);
  }
  if (out.empty())
    throw InvalidInput("no alpha given");
  return out;
}

double nowMs() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

PointMatrix exampleSamples(int n, std::uint64_t seed) {
  if (n < 1)
    throw InvalidInput("example sample count must be positive");
  // A Dubins-like flight: constant speed v ~ N(60, 4) m/s truncated to [50, 70], turn rate
  // w ~ N(0.05, 0.01) rad/s truncated to [0.03, 0.07], flown for 20 s from the origin heading +x,
  // plus 5 m of isotropic position noise. The result is a curved, skewed cloud: not Gaussian.
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> speed(60.0, 4.0), rate(0.05, 0.01), noise(0.0, 5.0);
  auto truncated = [&rng](std::normal_distribution<double>& d, double lo, double hi) {
    for (;;) {
      const double v = d(rng);
      if (v >= lo && v <= hi)
        return v;
    }
  };
  PointMatrix out(n, 2);
  constexpr double t = 20.0;
  for (int i = 0; i < n; ++i) {
    const double v = truncated(speed, 50.0, 70.0);
    const double w = truncated(rate, 0.03, 0.07);
    const double r = v / w;
    out(i, 0) = r * std::sin(w * t) + noise(rng);
    out(i, 1) = r * (1.0 - std::cos(w * t)) + noise(rng);
  }
  return out;
}

int runExample(int n, std::uint64_t seed, const std::string& out) {
  const PointMatrix points = exampleSamples(n, seed);
  if (out == "-") {
    writePointsCsv(std::cout, points);
    return 0;
  }
  std::ofstream file(out);
  if (!file)
    throw InvalidInput(out + ": cannot be opened for writing");
  writePointsCsv(file, points);
  return file ? 0 : 1;
}

}  // namespace obspace::cli
