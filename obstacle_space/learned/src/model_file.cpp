#include "model_file.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include <obspace/obstacle_space/error.hpp>

namespace obspace::detail {
namespace {

// Bounds on a network a model file may describe: 16x the shipped sizes and more. They keep a
// corrupt header from building a network of gigabytes before its weights fail to load.
constexpr int kMaxWidth = 4096, kMaxHeads = 64, kMaxLayers = 32;
constexpr int kMaxCount = 1000000;  // accepted sample counts

nlohmann::json configJson(const NnConfig& c) {
  return {{"d_model", c.d_model},
          {"heads", c.heads},
          {"layers", c.layers},
          {"feedforward", c.feedforward},
          {"head_hidden", c.head_hidden},
          {"dropout", c.dropout},
          {"input", c.input},
          {"output", c.output},
          {"directions", c.directions}};
}

// Model files written before whitened input and support output have neither key.
NnConfig configFrom(const nlohmann::json& j) {
  NnConfig c{j.at("d_model").get<int>(),     j.at("heads").get<int>(),
             j.at("layers").get<int>(),      j.at("feedforward").get<int>(),
             j.at("head_hidden").get<int>(), j.at("dropout").get<double>()};
  c.input = j.value("input", std::string("minmax"));
  c.output = j.value("output", std::string("quad"));
  c.directions = j.value("directions", 16);
  checkConfig(c);
  return c;
}

void checkCalibration(const std::vector<double>& alphas, const std::vector<double>& scales,
                      const std::string& where) {
  if (alphas.empty() || alphas.size() != scales.size())
    throw InvalidInput(where + ": corrupt model header (one scale per alpha is needed)");
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    if (!(alphas[k] > 0.0 && alphas[k] < 1.0) || (k > 0 && !(alphas[k] > alphas[k - 1])))
      throw InvalidInput(where + ": corrupt model header (alphas must increase within (0, 1))");
    if (!(scales[k] > 0.0) || !std::isfinite(scales[k]))
      throw InvalidInput(where + ": corrupt model header (calibration scales must be positive)");
  }
}

nlohmann::json fitJson(const FitRecord& f) {
  return {{"alphas", f.alphas},
          {"coverage_q001", f.coverage_q001},
          {"tasks", f.tasks},
          {"measured_by", f.measured_by}};
}

}  // namespace

void checkFit(const FitRecord& f, const std::string& where) {
  if (f.empty() && f.coverage_q001.empty())
    return;
  const std::string bad = where + ": corrupt fit record ";
  if (f.alphas.size() != f.coverage_q001.size() || f.tasks < 1)
    throw InvalidInput(bad + "(one quantile per alpha and tasks >= 1 are needed)");
  for (std::size_t k = 0; k < f.alphas.size(); ++k) {
    if (!(f.alphas[k] > 0.0 && f.alphas[k] < 1.0) || (k > 0 && !(f.alphas[k] > f.alphas[k - 1])))
      throw InvalidInput(bad + "(alphas must increase within (0, 1))");
    if (!(f.coverage_q001[k] >= 0.0 && f.coverage_q001[k] <= 1.0))
      throw InvalidInput(bad + "(quantiles must lie in [0, 1])");
  }
}

void checkConfig(const NnConfig& c) {
  if (c.d_model < 4 || c.heads < 1 || c.d_model % c.heads != 0 || c.layers < 1 ||
      c.feedforward < 1 || c.head_hidden < 1 || !(c.dropout >= 0.0 && c.dropout < 1.0)) {
    throw InvalidInput("invalid network sizes (d_model must be a multiple of heads)");
  }
  if (c.d_model > kMaxWidth || c.heads > kMaxHeads || c.layers > kMaxLayers ||
      c.feedforward > kMaxWidth || c.head_hidden > kMaxWidth) {
    throw InvalidInput("network sizes out of range (widths <= " + std::to_string(kMaxWidth) +
                       ", heads <= " + std::to_string(kMaxHeads) +
                       ", layers <= " + std::to_string(kMaxLayers) + ")");
  }
  if (c.input != "minmax" && c.input != "whiten" && c.input != "whiten-scale") {
    throw InvalidInput("network input must be minmax, whiten or whiten-scale, not '" + c.input +
                       "'");
  }
  if (c.output != "quad" && c.output != "support")
    throw InvalidInput("network output must be quad or support, not '" + c.output + "'");
  if (c.output == "support" && (c.directions < 3 || c.directions > 64))
    throw InvalidInput("support output needs 3 to 64 directions");
}

std::string modelHeaderJson(const ModelState& s) {
  const auto pair = [](const Point2& p) { return std::vector<double>{p.x(), p.y()}; };
  return nlohmann::json{{"family", s.family},
                        {"protocol", s.protocol},
                        {"config", configJson(s.config)},
                        {"alphas", s.alphas},
                        {"scales", s.scales},
                        {"normalization", s.fixed ? "fixed" : "set"},
                        {"fixed_lo", s.fixed ? pair(s.fixed->lo) : std::vector<double>{}},
                        {"fixed_span", s.fixed ? pair(s.fixed->span) : std::vector<double>{}},
                        {"visible_min", s.visible_min},
                        {"visible_max", s.visible_max},
                        {"fit", s.fit.empty() ? nlohmann::json() : fitJson(s.fit)},
                        {"manifest", nlohmann::json::parse(s.manifest)}}
      .dump();
}

ModelState parseModelHeader(const Container& c, const std::string& where) {
  ModelState s;
  try {
    const auto h = nlohmann::json::parse(c.header);
    s.family = h.at("family").get<std::string>();
    s.protocol = h.at("protocol").get<std::string>();
    try {
      s.config = configFrom(h.at("config"));
    } catch (const InvalidInput& e) {
      throw InvalidInput(where + ": corrupt model header (" + e.what() + ")");
    }
    s.visible_min = h.value("visible_min", 0);
    s.visible_max = h.value("visible_max", 0);
    if (s.visible_min < 0 || s.visible_max < s.visible_min || s.visible_max > kMaxCount)
      throw InvalidInput(where + ": corrupt model sample-count range");
    s.alphas = h.at("alphas").get<std::vector<double>>();
    s.scales = h.at("scales").get<std::vector<double>>();
    s.manifest = h.at("manifest").dump();
    if (h.contains("fit") && !h.at("fit").is_null()) {
      const auto& f = h.at("fit");
      s.fit.alphas = f.at("alphas").get<std::vector<double>>();
      s.fit.coverage_q001 = f.at("coverage_q001").get<std::vector<double>>();
      s.fit.tasks = f.at("tasks").get<int>();
      s.fit.measured_by = f.value("measured_by", "");
    }
    const std::string norm = h.at("normalization").get<std::string>();
    if (norm == "fixed") {
      const auto lo = h.at("fixed_lo").get<std::vector<double>>();
      const auto span = h.at("fixed_span").get<std::vector<double>>();
      if (lo.size() != 2 || span.size() != 2 || !std::isfinite(lo[0]) || !std::isfinite(lo[1]) ||
          !(span[0] > 0.0) || !(span[1] > 0.0) || !std::isfinite(span[0]) ||
          !std::isfinite(span[1])) {
        throw InvalidInput(where + ": corrupt model normaliser");
      }
      s.fixed = Normalizer{Point2(lo[0], lo[1]), Point2(span[0], span[1])};
    } else if (norm != "set") {
      throw InvalidInput(where + ": corrupt model header (normalization '" + norm + "')");
    }
    if (c.sections.size() != 1)
      throw InvalidInput(where + ": corrupt model header (one weight section expected)");
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(where + ": corrupt model header (" + e.what() + ")");
  }
  checkCalibration(s.alphas, s.scales, where);
  checkFit(s.fit, where);
  return s;
}

}  // namespace obspace::detail
