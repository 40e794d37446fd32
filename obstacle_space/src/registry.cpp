#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/generators.hpp>

#include <algorithm>

namespace obspace {
namespace {
constexpr std::string_view kMultiPrefix = "multi-";
}  // namespace

GeneratorRegistry::GeneratorRegistry() {
  entries_.push_back(
      {"bb", "bounding box of the KDE's alpha highest-density region (baseline)",
       [](const GeneratorConfig& c) { return std::make_shared<BoundingBoxGenerator>(c.kde); }});
  entries_.push_back(
      {"expert", "ILP heuristic with its mass target tuned until sample coverage is alpha",
       [](const GeneratorConfig& c) {
         return std::make_shared<ExpertGenerator>(c.kde, c.expert_frames, c.expert_tolerance);
       }});
  entries_.push_back({"gauss", "principal-axis rectangle of the chi-square Gaussian ellipse",
                      [](const GeneratorConfig&) { return std::make_shared<GaussGenerator>(); }});
  entries_.push_back(
      {"hotelling", "Gaussian fit, rectangle of the Hotelling T^2 prediction ellipse",
       [](const GeneratorConfig&) { return std::make_shared<HotellingGenerator>(); }});
  entries_.push_back({"multi",
                      "union of up to multi_parts convex parts (k-means modes, allocated mass)",
                      [this](const GeneratorConfig& c) {
                        if (c.multi_base == "multi")
                          throw InvalidInput("multi: the base method cannot be multi itself");
                        MultiOptions o;
                        o.max_parts = c.multi_parts;
                        o.prefer_fewer = c.multi_prefer_fewer;
                        return std::make_shared<MultiPartGenerator>(make(c.multi_base, c), o);
                      }});
  entries_.push_back({"ilp", "paper Algorithm 1 (ILP heuristic) on the KDE grid, parallelogram",
                      [](const GeneratorConfig& c) {
                        return std::make_shared<IlpGenerator>(c.kde, c.ilp_frames);
                      }});
  entries_.push_back(
      {"tolerance", "distribution-free per-task tolerance region (split samples, order statistic)",
       [](const GeneratorConfig& c) {
         return std::make_shared<ToleranceGenerator>(c.tolerance_delta, c.tolerance_seed);
       }});
  entries_.push_back({"optimal", "minimum-area box of KDE mass alpha over a dense frame set",
                      [](const GeneratorConfig& c) {
                        return std::make_shared<OptimalGenerator>(c.kde, c.optimal_frames,
                                                                  c.optimal_refine);
                      }});
}

GeneratorRegistry& GeneratorRegistry::instance() {
  static GeneratorRegistry registry;
  return registry;
}

void GeneratorRegistry::add(std::string name, std::string description, Factory factory) {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (const Entry& e : entries_) {
    if (e.name == name)
      throw InvalidInput("generator '" + name + "' is already registered");
  }
  entries_.push_back({std::move(name), std::move(description), std::move(factory)});
}

bool GeneratorRegistry::contains(std::string_view name) const {
  if (name.starts_with(kMultiPrefix) && name.size() > kMultiPrefix.size())
    return contains(name.substr(kMultiPrefix.size()));
  const std::lock_guard<std::mutex> lock(mutex_);
  return std::any_of(entries_.begin(), entries_.end(),
                     [&](const Entry& e) { return e.name == name; });
}

GeneratorRegistry::Entry GeneratorRegistry::find(std::string_view name) const {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const Entry& e : entries_) {
      if (e.name == name)
        return e;
    }
  }
  std::string known;
  for (const std::string& n : names())
    known += (known.empty() ? "" : ", ") + n;
  // Methods that another obspace library registers: say which one, not just "unknown".
  if (name == "nn") {
    throw InvalidInput(
        "method 'nn' (the learned generator) is not registered: it is provided by the library "
        "obspace::learned; link it and call obspace::registerLearnedGenerators() (registered "
        "now: " +
        known + ")");
  }
  throw InvalidInput("unknown method '" + std::string(name) + "' (known: " + known + ")");
}

GeneratorPtr GeneratorRegistry::make(std::string_view name, const GeneratorConfig& config) const {
  if (name.starts_with(kMultiPrefix) && name.size() > kMultiPrefix.size()) {
    GeneratorConfig c = config;  // "multi-<base>": multi over that base method
    c.multi_base = std::string(name.substr(kMultiPrefix.size()));
    return find("multi").factory(c);
  }
  return find(name).factory(config);
}

std::vector<std::string> GeneratorRegistry::names() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out;
  for (const Entry& e : entries_)
    out.push_back(e.name);
  std::sort(out.begin(), out.end());
  return out;
}

std::string GeneratorRegistry::description(std::string_view name) const {
  if (name.starts_with(kMultiPrefix) && name.size() > kMultiPrefix.size())
    return "multi over " + find(name.substr(kMultiPrefix.size())).description;
  return find(name).description;
}

GeneratorPtr makeGenerator(std::string_view name, const GeneratorConfig& config) {
  return GeneratorRegistry::instance().make(name, config);
}

}  // namespace obspace
