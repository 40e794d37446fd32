#pragma once
/// \file
/// The generator interface (samples + alpha -> convex polygon) and the registry by name.

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include <obspace/obstacle_space/kde.hpp>
#include <obspace/obstacle_space/polygon.hpp>
#include <obspace/obstacle_space/samples.hpp>
#include <obspace/obstacle_space/space.hpp>

namespace obspace {

/// Builds a probabilistic obstacle space: a convex polygon meant to hold share alpha of the
/// distribution that the samples were drawn from.
///
/// const methods are thread-safe: one generator may serve several threads at once.
class Generator {
 public:
  virtual ~Generator() = default;
  /// The obstacle space of the samples at confidence alpha in (0, 1); throws InvalidInput on a
  /// bad alpha. Deterministic: the same samples and alpha give the same polygon.
  virtual ConvexPolygon generate(const Samples& samples, double alpha) const = 0;
  /// The obstacle space as convex parts. One part, generate()'s polygon, unless the generator
  /// builds unions (`multi`); a multi-part generator's generate() returns the hull of its parts.
  virtual ObstacleSpace generateSpace(const Samples& samples, double alpha) const {
    return ObstacleSpace(generate(samples, alpha));
  }
  /// Registry name ("bb", "ilp", ...).
  virtual std::string_view name() const = 0;
  /// The fewest samples generate() accepts (a learned generator serves the counts it was trained
  /// for; multi splits no part smaller than its base's minimum).
  virtual Eigen::Index minSamples() const { return Samples::kMinCount; }
};

using GeneratorPtr = std::shared_ptr<const Generator>;

/// Settings shared by the registry's factories; every field has a documented default.
struct GeneratorConfig {
  KdeOptions kde{};                    ///< KDE used by bb, ilp, expert and optimal
  int ilp_frames = 1;                  ///< ilp: frames searched (1: the principal-axes rectangle)
  int optimal_frames = 48;             ///< optimal: frames of the coarse pass (frameFamily)
  int optimal_refine = 2;              ///< optimal: best coarse frames refined (0: exhaustive)
  int expert_frames = 16;              ///< expert: frames tried by generate(), smallest kept
  double expert_tolerance = 0.005;     ///< expert: coverage may exceed alpha by at most this
  double tolerance_delta = 0.05;       ///< tolerance: allowed probability of coverage below alpha
  std::uint64_t tolerance_seed = 1;    ///< tolerance: seed of the fit/calibration split
  std::string multi_base = "ilp";      ///< multi: the single-part method of each part
  int multi_parts = 3;                 ///< multi: most parts (1: exactly multi_base)
  double multi_prefer_fewer = 0.8;     ///< multi: k parts must beat fewer by this area factor
  std::string nn_model;                ///< nn: model file (empty: the shipped model of nn_family)
  std::string nn_family;               ///< nn: the family the model must be trained for
  std::string nn_protocol = "family";  ///< nn: which shipped model when nn_model is empty
  bool nn_any_family = false;  ///< nn: accept a model of another family (to measure transfer)
};

/// Registry of generators by name. The classical ones (bb, ilp, expert, optimal, gauss, tolerance)
/// (and multi, hotelling) are present from the start; the learned generator `nn` is added by
/// obspace::learned's registerLearnedGenerators() (asking for it before gives an error naming that
/// library), and add() registers more. Thread-safe.
class GeneratorRegistry {
 public:
  using Factory = std::function<GeneratorPtr(const GeneratorConfig&)>;

  /// The process-wide registry.
  static GeneratorRegistry& instance();

  /// Registers a factory; throws InvalidInput if the name is taken.
  void add(std::string name, std::string description, Factory factory);
  /// A generator by name; throws InvalidInput naming the known ones if the name is unknown.
  /// "multi-<base>" (for example multi-nn) is multi with multi_base = <base>.
  GeneratorPtr make(std::string_view name, const GeneratorConfig& config = {}) const;
  /// True if the name is registered.
  bool contains(std::string_view name) const;
  /// Registered names, sorted.
  std::vector<std::string> names() const;
  /// One-line description of a registered name.
  std::string description(std::string_view name) const;

 private:
  GeneratorRegistry();
  struct Entry {
    std::string name;
    std::string description;
    Factory factory;
  };
  Entry find(std::string_view name) const;
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
};

/// Convenience: GeneratorRegistry::instance().make(name, config).
GeneratorPtr makeGenerator(std::string_view name, const GeneratorConfig& config = {});

}  // namespace obspace
