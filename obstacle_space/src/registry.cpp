#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/generators.hpp>
#include <obspace/obstacle_space/runtime.hpp>

#include <algorithm>

namespace obspace {
namespace {
constexpr std::string_view kMultiPrefix = "multi-";

// The KDE options bb, ilp, expert and optimal read.
KdeOptions readKde(OptionReader& r) {
  KdeOptions k;
  k.grid_size = r.integer("grid", k.grid_size, 16, 2048);
  k.bandwidth_scale = r.number("bandwidth_scale", k.bandwidth_scale, 1e-3, 1e3);
  k.padding = r.number("padding", k.padding, 3.0, 100.0);
  return k;
}

std::vector<OptionSpec> kdeSpecs(std::vector<OptionSpec> more) {
  const KdeOptions k;
  std::vector<OptionSpec> out{
      {"grid", std::to_string(k.grid_size), "KDE grid cells per axis, in [16, 2048]"},
      {"bandwidth_scale", "1", "factor on Scott's bandwidth n^(-1/6), in [0.001, 1000]"},
      {"padding", "4", "KDE margin beyond the samples in kernel standard deviations, >= 3"}};
  out.insert(out.end(), more.begin(), more.end());
  return out;
}

// Builds a generator with a reader over its options; the reader refuses what it did not read.
template <typename Make>
GeneratorRegistry::Factory withReader(std::string method, Make make) {
  return [method = std::move(method), make](const MethodOptions& options) -> GeneratorPtr {
    OptionReader r(method, options);
    GeneratorPtr g = make(r);
    r.finish();
    return g;
  };
}

// bb and expert: the KDE's baseline and the tuned ILP heuristic.
void addKdeBaselines(GeneratorRegistry& g, const std::shared_ptr<const FftPlanCache>& plans) {
  g.add("bb", "bounding box of the KDE's alpha highest-density region (baseline)", kdeSpecs({}),
        withReader("bb", [plans](OptionReader& r) {
          return std::make_shared<BoundingBoxGenerator>(BbOptions{readKde(r)}, plans);
        }));
  g.add("expert", "ILP heuristic with its mass target tuned until sample coverage is alpha",
        kdeSpecs({{"frames", "16", "frames tried, the smallest kept"},
                  {"tolerance", "0.005", "coverage may exceed alpha by at most this"}}),
        withReader("expert", [plans](OptionReader& r) {
          ExpertOptions o;
          o.kde = readKde(r);
          o.frames = r.integer("frames", o.frames, 1, 100000);
          o.tolerance = r.number("tolerance", o.tolerance, 1e-6, 0.499999);
          return std::make_shared<ExpertGenerator>(o, plans);
        }));
}

// gauss and hotelling: the Gaussian closed forms.
void addGaussians(GeneratorRegistry& g) {
  g.add("gauss", "principal-axis rectangle of the chi-square Gaussian ellipse", {},
        withReader("gauss", [](OptionReader&) { return std::make_shared<GaussGenerator>(); }));
  g.add("hotelling", "Gaussian fit, rectangle of the Hotelling T^2 prediction ellipse", {},
        withReader("hotelling",
                   [](OptionReader&) { return std::make_shared<HotellingGenerator>(); }));
}

// multi: a union of parts, each made by a base method of the same registry.
void addMulti(GeneratorRegistry& g) {
  g.add("multi", "union of up to `parts` convex parts (k-means modes, allocated mass)",
        {{"base", "ilp", "the single-part method of each part (options base.KEY go to it)"},
         {"parts", "3", "most parts, in [1, 8] (1: exactly the base method)"},
         {"prefer_fewer", "0.8", "k parts replace fewer only below this share of their area"},
         {"min_share", "0.08", "a part's cluster holds at least this share of the samples"},
         {"kmeans_restarts", "4", "seeded k-means++ starts besides the farthest-point one"},
         {"seed", "1", "seed of the k-means++ starts"}},
        withReader("multi", [&g](OptionReader& r) {
          const std::string base = r.text("base", "ilp");
          if (base == "multi" || base.starts_with(kMultiPrefix))
            throw InvalidInput("multi: the base method cannot be multi itself");
          MultiOptions o;
          o.max_parts = r.integer("parts", o.max_parts, 1, 8);
          o.prefer_fewer = r.number("prefer_fewer", o.prefer_fewer, 0.01, 1.0);
          o.min_share = r.number("min_share", o.min_share, 1e-3, 0.49);
          o.kmeans_restarts = r.integer("kmeans_restarts", o.kmeans_restarts, 0, 1000);
          o.seed = r.seed("seed", o.seed);
          return std::make_shared<MultiPartGenerator>(g.make(base, r.nested("base")), o);
        }));
}

// ilp: paper Algorithm 1.
void addIlp(GeneratorRegistry& g, const std::shared_ptr<const FftPlanCache>& plans) {
  g.add("ilp", "paper Algorithm 1 (ILP heuristic) on the KDE grid, parallelogram",
        kdeSpecs({{"frames", "1", "frames searched (1: the principal axes)"}}),
        withReader("ilp", [plans](OptionReader& r) {
          IlpOptions o;
          o.kde = readKde(r);
          o.frames = r.integer("frames", o.frames, 1, 100000);
          return std::make_shared<IlpGenerator>(o, plans);
        }));
}

// tolerance: the distribution-free per-task region.
void addTolerance(GeneratorRegistry& g) {
  g.add("tolerance", "distribution-free per-task tolerance region (split samples, order statistic)",
        {{"delta", "0.05", "allowed probability of coverage below alpha"},
         {"seed", "1", "seed of the sample split"}},
        withReader("tolerance", [](OptionReader& r) {
          ToleranceOptions o;
          o.delta = r.number("delta", o.delta, 1e-6, 0.999999);
          o.seed = r.seed("seed", o.seed);
          return std::make_shared<ToleranceGenerator>(o);
        }));
}

// optimal: the minimum-area box of KDE mass alpha (the reference).
void addOptimal(GeneratorRegistry& g, const std::shared_ptr<const FftPlanCache>& plans) {
  g.add("optimal", "minimum-area box of KDE mass alpha over a dense frame set",
        kdeSpecs({{"frames", "48", "frames of the coarse pass"},
                  {"refine", "2", "best coarse frames refined on the full grid (0: exhaustive)"},
                  {"refine_evaluations", "10", "boxes each refinement evaluates"}}),
        withReader("optimal", [plans](OptionReader& r) {
          OptimalOptions o;
          o.kde = readKde(r);
          o.frames = r.integer("frames", o.frames, 1, 100000);
          o.refine_starts = r.integer("refine", o.refine_starts, 0, 100000);
          o.refine_evaluations = r.integer("refine_evaluations", o.refine_evaluations, 1, 100000);
          return std::make_shared<OptimalGenerator>(o, plans);
        }));
}

}  // namespace

// The classical generators, in the order the registry lists them.
GeneratorRegistry::GeneratorRegistry() {
  addKdeBaselines(*this, plans_);
  addGaussians(*this);
  addMulti(*this);
  addIlp(*this, plans_);
  addTolerance(*this);
  addOptimal(*this, plans_);
}

const GeneratorRegistry& builtinGenerators() {
  static const GeneratorRegistry registry;
  return registry;
}

const GeneratorRegistry& Runtime::registry() const {
  return generators ? *generators : builtinGenerators();
}

void GeneratorRegistry::add(std::string name, std::string description,
                            std::vector<OptionSpec> options, Factory factory) {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (const Entry& e : entries_) {
    if (e.name == name)
      throw InvalidInput("generator '" + name + "' is already registered");
  }
  entries_.push_back(
      {std::move(name), std::move(description), std::move(options), std::move(factory)});
}

bool GeneratorRegistry::remove(std::string_view name) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = std::find_if(entries_.begin(), entries_.end(),
                               [&](const Entry& e) { return e.name == name; });
  if (it == entries_.end())
    return false;
  entries_.erase(it);
  return true;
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
        "obspace::learned; link it, call obspace::registerLearnedGenerators(registry) and pass "
        "that registry (Runtime::generators) (registered now: " +
        known + ")");
  }
  throw InvalidInput("unknown method '" + std::string(name) + "' (known: " + known + ")");
}

GeneratorPtr GeneratorRegistry::make(std::string_view name, const MethodOptions& options) const {
  if (name.starts_with(kMultiPrefix) && name.size() > kMultiPrefix.size()) {
    MethodOptions o = options;  // "multi-<base>": multi over that base method
    o.set("base", std::string(name.substr(kMultiPrefix.size())));
    return find("multi").factory(o);
  }
  return find(name).factory(options);
}

std::vector<OptionSpec> GeneratorRegistry::options(std::string_view name) const {
  if (name.starts_with(kMultiPrefix) && name.size() > kMultiPrefix.size())
    return find("multi").options;
  return find(name).options;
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

GeneratorPtr makeGenerator(std::string_view name, const MethodOptions& options) {
  return builtinGenerators().make(name, options);
}

}  // namespace obspace
