// obspace._core: spaces, certificates, the planar field and the obstacle families for Python.
// Links no LibTorch: nn enters the package's generator registry (runtime.hpp, owned here) when
// obspace._nn is imported (python/obspace/__init__.py does that on the first nn request).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <obspace/collision/collision.hpp>
#include <obspace/obstacle_space/generator.hpp>
#include <obspace/obstacle_space/version.hpp>
#include <obspace/scenarios/certify.hpp>
#include <obspace/scenarios/family.hpp>
#include <obspace/scenarios/records.hpp>

#include "arrays.hpp"
#include "runtime.hpp"

namespace obspace::python {
namespace {

// The package's runtime, owned by this module (the others reach it through _runtime).
PackageRuntime& ownRuntime() {
  static PackageRuntime runtime;
  return runtime;
}

const GeneratorRegistry& registry() {
  return *ownRuntime().registry;
}

// A generated space with what made it: the generator's identity, alpha and the sample count (what
// a certificate is checked against before it is applied).
struct Space {
  ObstacleSpace space;
  Identity identity;
  double alpha = 0.0;
  Eigen::Index samples = 0;
  double scale = 1.0;  // applied certificate scale (1: none)
};

using Options = std::map<std::string, std::string>;

MethodOptions methodOptions(const Options& given) {
  MethodOptions o;
  for (const auto& [key, value] : given)
    o.set(key, value);
  return o;
}

py::dict identityDict(const Identity& id) {
  py::module_ json = py::module_::import("json");
  return json.attr("loads")(scenarios::identityJson(id));
}

Space generate(const Array& samples, double alpha, const std::string& method,
               const Options& options) {
  requireAlpha(alpha);
  const GeneratorPtr g = registry().make(method, methodOptions(options));
  Samples s(toPoints(samples, "samples"));
  py::gil_scoped_release release;
  ObstacleSpace space = g->generateSpace(s, alpha);
  return {std::move(space), g->identity(), alpha, s.size()};
}

std::vector<Space> generateBatch(const std::vector<Array>& sets, const std::vector<double>& alphas,
                                 const std::string& method, const Options& options) {
  if (alphas.size() != sets.size())
    throw InvalidInput("alphas: " + std::to_string(alphas.size()) + " given for " +
                       std::to_string(sets.size()) + " sample sets (one each, or one for all)");
  for (double a : alphas)
    requireAlpha(a);
  const GeneratorPtr g = registry().make(method, methodOptions(options));
  std::vector<Samples> samples;
  samples.reserve(sets.size());
  for (std::size_t k = 0; k < sets.size(); ++k)
    samples.emplace_back(toPoints(sets[k], ("samples[" + std::to_string(k) + "]").c_str()));
  std::vector<std::optional<Space>> out(sets.size());
  {
    py::gil_scoped_release release;
    std::vector<double> distinct = alphas;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    for (double alpha : distinct) {  // one batched call per alpha
      std::vector<const Samples*> group;
      std::vector<std::size_t> where;
      for (std::size_t k = 0; k < sets.size(); ++k)
        if (alphas[k] == alpha) {
          group.push_back(&samples[k]);
          where.push_back(k);
        }
      std::vector<ObstacleSpace> spaces = g->generateSpaces(group, alpha);
      for (std::size_t j = 0; j < where.size(); ++j)
        out[where[j]] = Space{std::move(spaces[j]), g->identity(), alpha, group[j]->size()};
    }
  }
  std::vector<Space> result;
  result.reserve(out.size());
  for (auto& s : out)
    result.push_back(std::move(*s));
  return result;
}

scenarios::Certificate certify(const std::string& method, const std::string& family,
                               const std::vector<double>& alphas, double delta, int samples,
                               const std::string& rule, double confidence_delta, int calibration,
                               int truth, const std::vector<double>& lead_times, std::uint64_t seed,
                               int threads, const Options& options) {
  scenarios::makeFamily(family);  // names the known families when unknown
  scenarios::CertifyConfig c;
  c.family = family;
  c.method.method = method;
  c.method.samples = samples;
  c.method.options = methodOptions(options);
  c.method.options.context["family"] = family;  // as obspace certify: nn takes its model's family
  c.alphas = alphas;
  c.delta = delta;
  c.rule = scenarios::parseRule(rule);
  c.confidence_delta = confidence_delta;
  c.calibration_instances = calibration;
  c.truth = truth;
  c.lead_times = lead_times;
  c.seed = seed;
  c.threads = threads;
  c.runtime = ownRuntime().runtime();
  if (samples < Samples::kMinCount)
    throw InvalidInput("samples: " + std::to_string(samples) + " per task, at least " +
                       std::to_string(Samples::kMinCount) + " needed");
  if (truth < 1000)
    throw InvalidInput("truth: at least 1000 truth samples per instance (as obspace certify)");
  for (double a : alphas)
    requireAlpha(a);
  py::gil_scoped_release release;
  return scenarios::certify(c);
}

std::vector<ObstacleSpace> fieldSpaces(const py::sequence& items) {
  std::vector<ObstacleSpace> spaces;
  for (std::size_t k = 0; k < items.size(); ++k) {
    py::handle item = items[k];
    if (py::isinstance<Space>(item)) {
      spaces.push_back(item.cast<const Space&>().space);
      continue;
    }
    const std::string what = "spaces[" + std::to_string(k) + "]";
    const PointMatrix v = toPoints(item.cast<Array>(), what.c_str());
    std::vector<Point2> ccw;
    for (Eigen::Index i = 0; i < v.rows(); ++i)
      ccw.emplace_back(v(i, 0), v(i, 1));
    try {
      spaces.emplace_back(ConvexPolygon(std::move(ccw)));
    } catch (const InvalidInput& e) {
      throw InvalidInput(what + ": " + e.what());
    }
  }
  return spaces;
}

// Median time [ns] of one call of f over reps calls (the benchmark helpers: the C++ side of a
// Python overhead measurement).
template <typename F>
double medianNs(int reps, F&& f) {
  std::vector<double> t(static_cast<std::size_t>(std::max(reps, 1)));
  for (double& x : t) {
    const auto a = std::chrono::steady_clock::now();
    f();
    x = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - a).count();
  }
  std::nth_element(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(t.size() / 2), t.end());
  return t[t.size() / 2];
}

// Space's queries: contains, distance, coverage and scaled.
void bindSpaceQueries(py::class_<Space>& c) {
  c.def(
       "contains",
       [](const Space& s, const Array& points) {
         return eachPoint<bool>(points, [&](const Point2& p) { return s.space.contains(p); });
       },
       py::arg("points"),
       "contains(points) -> bool array: True where a point (a row of an (m, 2) array) lies\n"
       "inside or on the boundary of some part; a (2,) point gives one bool.")
      .def(
          "distance",
          [](const Space& s, const Array& points) {
            return eachPoint<double>(points, [&](const Point2& p) { return s.space.distance(p); });
          },
          py::arg("points"),
          "distance(points) -> float array: Euclidean distance [m] from each point to the\n"
          "union (0 inside).")
      .def(
          "coverage",
          [](const Space& s, const Array& points) {
            const PointMatrix p = toQueryPoints(points, "points", nullptr);
            return s.space.coverage(p);
          },
          py::arg("points"), "coverage(points) -> float: share of the rows inside the space.")
      .def(
          "scaled",
          [](const Space& s, double factor) {
            if (!(factor > 0.0) || !std::isfinite(factor))
              throw InvalidInput("factor: a finite number > 0 is needed");
            Space out = s;
            out.space = s.space.scaled(factor);
            out.scale = s.scale * factor;
            return out;
          },
          py::arg("factor"),
          "scaled(factor) -> Space: every part scaled about its own centroid. The result no\n"
          "longer matches a certificate (it is refused by Certificate.apply).");
}

void bindSpace(py::module_& m) {
  py::class_<Space> c(m, "Space",
                      "A probabilistic obstacle space: the union of one or more convex parts [m],\n"
                      "with the identity of the generator that made it (what certificates check).");
  c.def_property_readonly(
       "parts",
       [](const Space& s) {
         py::list parts;
         for (const ConvexPolygon& p : s.space.parts())
           parts.append(fromVertices(p.vertices()));
         return parts;
       },
       "The convex parts, each a (k, 2) array of counter-clockwise vertices [m].")
      .def_property_readonly(
          "area", [](const Space& s) { return s.space.area(); },
          "Exact area of the union of the parts [m^2].")
      .def_property_readonly(
          "identity", [](const Space& s) { return identityDict(s.identity); },
          "What made the space: the method and every option that changes it (for nn the\n"
          "model's checksum); descriptive entries under 'noted'.")
      .def_readonly("alpha", &Space::alpha, "The confidence level the space was made for.")
      .def_readonly("samples", &Space::samples, "How many samples it was made from.")
      .def_readonly("certified_scale", &Space::scale,
                    "The certificate's scale applied to it (1.0: none).")
      .def_property_readonly(
          "method", [](const Space& s) { return s.identity.method(); }, "The generator's name.")
      .def("__len__", [](const Space& s) { return s.space.size(); })
      .def("__repr__", [](const Space& s) {
        return "<obspace.Space method=" + s.identity.method() +
               " alpha=" + py::repr(py::float_(s.alpha)).cast<std::string>() +
               " parts=" + std::to_string(s.space.size()) +
               " area=" + py::repr(py::float_(s.space.area())).cast<std::string>() + ">";
      });
  bindSpaceQueries(c);
}

void bindCertificate(py::module_& m) {
  using scenarios::Certificate;
  py::class_<Certificate>(m, "Certificate",
                          "A split-conformal certificate for one generator (its identity), one\n"
                          "sample count and one family (docs/certificates.md).")
      .def_static(
          "load",
          [](const std::filesystem::path& path) { return scenarios::loadCertificate(path); },
          py::arg("path"),
          "Certificate.load(path): reads a certificate file (obspace certify --out);\n"
          "FileNotFoundError when missing, ValueError when corrupt or of an older version.")
      .def(
          "save",
          [](const Certificate& c, const std::filesystem::path& path) {
            scenarios::saveCertificate(path, c);
          },
          py::arg("path"), "save(path): writes the certificate as JSON.")
      .def(
          "apply",
          [](const Certificate& c, const Space& s, std::optional<double> lead_time,
             const std::string& family) {
            if (s.scale != 1.0)
              throw InvalidInput("the space is already scaled by a certificate");
            Space out = s;
            out.scale = c.scaleFor(s.identity, s.samples, s.alpha, lead_time, family, "lead_time");
            out.space = s.space.scaled(out.scale);
            return out;
          },
          py::arg("space"), py::arg("lead_time") = py::none(), py::arg("family") = "",
          "apply(space, lead_time=None, family='') -> Space: the space scaled by the\n"
          "certificate. ValueError unless the certificate is for the space's generator\n"
          "(identity), sample count, alpha, the family named, and (moving families) the lead\n"
          "time the samples describe.")
      .def(
          "scale",
          [](const Certificate& c, double alpha, std::optional<double> lead_time) {
            return lead_time ? c.scaleAt(alpha, *lead_time) : c.scaleAt(alpha);
          },
          py::arg("alpha"), py::arg("lead_time") = py::none(),
          "scale(alpha, lead_time=None) -> float: the certified scale.")
      .def_property_readonly("method", &Certificate::method)
      .def_readonly("family", &Certificate::family)
      .def_readonly("samples", &Certificate::samples)
      .def_readonly("alphas", &Certificate::alphas)
      .def_readonly("scales", &Certificate::scales, "Scales per lead time (rows) and alpha.")
      .def_readonly("lead_times", &Certificate::lead_times)
      .def_readonly("delta", &Certificate::delta)
      .def_property_readonly("rule",
                             [](const Certificate& c) { return scenarios::ruleName(c.rule); })
      .def_readonly("calibration_instances", &Certificate::calibration_instances)
      .def_property_readonly("identity",
                             [](const Certificate& c) { return identityDict(c.identity); })
      .def_property_readonly("guarantee", &scenarios::guaranteeSentence,
                             "The one sentence a planner can quote.")
      .def("to_json", &scenarios::certificateJson, "The certificate file's JSON text.")
      .def("__repr__", [](const Certificate& c) {
        return "<obspace.Certificate " + c.label() + " family=" + c.family + ">";
      });
}

void bindField(py::module_& m) {
  using collision::ObstacleField;
  py::class_<ObstacleField>(m, "Field",
                            "Static obstacle spaces with the ego's separation radius, checked\n"
                            "exactly in the plane (the collision layer the planners use).")
      .def(py::init([](const py::sequence& spaces, double radius) {
             if (!(radius > 0.0) || !std::isfinite(radius))
               throw InvalidInput("radius: the separation must be a finite number > 0 [m]");
             if (spaces.size() == 0)
               throw InvalidInput("spaces: at least one space or polygon is needed");
             return ObstacleField(fieldSpaces(spaces), radius);
           }),
           py::arg("spaces"), py::arg("radius"),
           "Field(spaces, radius): spaces are Space objects or (k, 2) arrays of\n"
           "counter-clockwise convex polygon vertices [m]; radius is the separation [m] > 0.")
      .def(
          "is_free",
          [](const ObstacleField& f, const Array& points) {
            return eachPoint<bool>(points, [&](const Point2& p) { return f.isFree(p); });
          },
          py::arg("points"),
          "is_free(points) -> bool array: True where a disc of the radius at the point is clear\n"
          "of every space.")
      .def(
          "segments_free",
          [](const ObstacleField& f, const Array& a, const Array& b, double margin) {
            bool sa = false, sb = false;
            const PointMatrix pa = toQueryPoints(a, "a", &sa), pb = toQueryPoints(b, "b", &sb);
            if (pa.rows() != pb.rows() || sa != sb)
              throw InvalidInput("a, b: " + std::to_string(pa.rows()) + " start and " +
                                 std::to_string(pb.rows()) + " end points (one end per start)");
            if (!(margin >= 0.0) || !std::isfinite(margin))
              throw InvalidInput("margin: a finite number >= 0 [m] is needed");
            return perRow<bool>(pa, sa, [&](Eigen::Index i) {
              return f.isSegmentFree(pa.row(i).transpose(), pb.row(i).transpose(), margin);
            });
          },
          py::arg("a"), py::arg("b"), py::arg("margin") = 0.0,
          "segments_free(a, b, margin=0) -> bool array: True where the disc of radius\n"
          "(radius + margin) swept straight from a[i] to b[i] is clear.")
      .def(
          "clearance",
          [](const ObstacleField& f, const Array& points) {
            return eachPoint<double>(points, [&](const Point2& p) { return f.clearance(p); });
          },
          py::arg("points"),
          "clearance(points) -> float array: distance [m] to the nearest space minus the radius\n"
          "(negative inside).")
      .def_property_readonly("radius", &ObstacleField::radius)
      .def_property_readonly("part_count", &ObstacleField::partCount)
      .def_property_readonly("memory_bytes", &ObstacleField::memoryBytes);
}

void bindFamilies(py::module_& m) {
  m.def(
      "_family_names", [] { return scenarios::familyNames(); }, "The known family names.");
  m.def(
      "_family_sample",
      [](const std::string& family, std::uint64_t instance_seed, int n, std::uint64_t seed,
         std::optional<double> t) {
        if (n < 1)
          throw InvalidInput("n: at least one sample");
        const scenarios::InstancePtr instance =
            scenarios::makeFamily(family)->instance(instance_seed);
        scenarios::Rng rng(scenarios::streamSeed("sample", seed));  // as obspace sample draws
        PointMatrix p;
        {
          py::gil_scoped_release release;
          p = t ? instance->sampleAt(*t, n, rng) : instance->sample(n, rng);
        }
        return fromPoints(p);
      },
      py::arg("family"), py::arg("instance_seed"), py::arg("n"), py::arg("seed"),
      py::arg("t") = py::none());
  m.def(
      "_family_describe",
      [](const std::string& family, std::uint64_t instance_seed) {
        return py::module_::import("json").attr("loads")(
            scenarios::makeFamily(family)->instance(instance_seed)->describe());
      },
      py::arg("family"), py::arg("instance_seed"));
}

void bindBenchmarks(py::module_& m) {
  m.def(
      "_cxx_generate_ns",
      [](const Array& samples, double alpha, const std::string& method, const Options& options,
         int reps) {
        const GeneratorPtr g = registry().make(method, methodOptions(options));
        const Samples s(toPoints(samples, "samples"));
        py::gil_scoped_release release;
        return medianNs(reps, [&] { (void)g->generateSpace(s, alpha); });
      },
      "Median C++ time [ns] of one generateSpace call (benchmark helper).");
  m.def(
      "_cxx_field_ns",
      [](const collision::ObstacleField& f, const Array& a, const Array& b, int reps) {
        const PointMatrix pa = toPoints(a, "a"), pb = toPoints(b, "b");
        py::gil_scoped_release release;
        bool sink = false;
        const double free_ns = medianNs(reps, [&] {
          for (Eigen::Index i = 0; i < pa.rows(); ++i)
            sink ^= f.isFree(pa.row(i).transpose());
        });
        const double seg_ns = medianNs(reps, [&] {
          for (Eigen::Index i = 0; i < pa.rows(); ++i)
            sink ^= f.isSegmentFree(pa.row(i).transpose(), pb.row(i).transpose());
        });
        return std::make_tuple(free_ns / static_cast<double>(pa.rows()),
                               seg_ns / static_cast<double>(pa.rows()), sink);
      },
      "Median C++ time [ns] per point of is_free and per segment of segments_free over the\n"
      "given points (benchmark helper).");
}

}  // namespace
}  // namespace obspace::python

PYBIND11_MODULE(_core, m) {
  using namespace obspace;
  using namespace obspace::python;
  m.doc() = "obspace's compiled core (no LibTorch); use the obspace package.";
  m.attr("__version__") = kVersion;
  m.attr("revision") = buildRevision();
  m.attr("_runtime") = py::capsule(&ownRuntime(), kRuntimeCapsule);
  m.attr("revision_dirty") = buildRevisionDirty();
  registerExceptions();
  bindSpace(m);
  bindCertificate(m);
  bindField(m);
  bindFamilies(m);
  bindBenchmarks(m);
  m.def("_generate", &generate, py::arg("samples"), py::arg("alpha"), py::arg("method"),
        py::arg("options"));
  m.def("_generate_batch", &generateBatch, py::arg("sets"), py::arg("alphas"), py::arg("method"),
        py::arg("options"));
  m.def("_certify", &certify);
  m.def("_methods", [] {
    std::vector<std::pair<std::string, std::string>> out;
    for (const std::string& name : registry().names())
      out.emplace_back(name, registry().description(name));
    return out;
  });
  m.def("_method_options", [](const std::string& name) {
    std::vector<std::tuple<std::string, std::string, std::string>> out;
    for (const OptionSpec& o : registry().options(name))
      out.emplace_back(o.key, o.fallback, o.description);
    return out;
  });
}
