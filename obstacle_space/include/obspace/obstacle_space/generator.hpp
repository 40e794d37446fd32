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
#include <obspace/obstacle_space/options.hpp>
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
  /// The spaces of many sample sets at one alpha, in order: generateSpace of each, unless
  /// batches() (a learned generator runs them as one batched forward pass per set size, whose
  /// last bits may differ from one set at a time). Throws as generateSpace would on any set.
  virtual std::vector<ObstacleSpace> generateSpaces(const std::vector<const Samples*>& sets,
                                                    double alpha) const {
    std::vector<ObstacleSpace> out;
    out.reserve(sets.size());
    for (const Samples* s : sets)
      out.push_back(generateSpace(*s, alpha));
    return out;
  }
  /// True if generateSpaces is faster than one set at a time (nn's batched forward pass).
  virtual bool batches() const { return false; }
  /// Registry name ("bb", "ilp", ...).
  virtual std::string_view name() const = 0;
  /// What makes this generator's spaces: name() and every option that changes them (for nn the
  /// model's checksum). Certificates are applied only to a generator of the identity they record.
  virtual Identity identity() const = 0;
  /// The fewest samples generate() accepts (a learned generator serves the counts it was trained
  /// for; multi splits no part smaller than its base's minimum).
  virtual Eigen::Index minSamples() const { return Samples::kMinCount; }
  /// The most samples generate() accepts (0: no limit; a learned generator's trained range).
  virtual Eigen::Index maxSamples() const { return 0; }
};

using GeneratorPtr = std::shared_ptr<const Generator>;

/// Registry of generators by name. A new registry holds the classical ones (bb, ilp, expert,
/// optimal, gauss, tolerance, hotelling, multi); the learned generator `nn` is added by
/// obspace::learned's registerLearnedGenerators(registry) (asking for it before gives an error
/// naming that library), and add() registers more. A program owns its registry and passes it down
/// (Runtime::generators); none is process-wide. Each factory parses and validates its method's own
/// options (an OptionReader: an option the method does not read is an error naming the method).
/// Thread-safe.
class GeneratorRegistry {
 public:
  using Factory = std::function<GeneratorPtr(const MethodOptions&)>;

  /// A registry of the classical generators.
  GeneratorRegistry();
  GeneratorRegistry(const GeneratorRegistry&) = delete;
  GeneratorRegistry& operator=(const GeneratorRegistry&) = delete;

  /// Registers a factory and the options it reads; throws InvalidInput if the name is taken.
  void add(std::string name, std::string description, std::vector<OptionSpec> options,
           Factory factory);
  /// Unregisters a name add() registered (a test's or a plugin's generator); false if it is not
  /// registered. Generators made from it before stay usable.
  bool remove(std::string_view name);
  /// A generator by name from its options; throws InvalidInput naming the known ones if the name
  /// is unknown, and the factory's InvalidInput for a bad or unread option. "multi-<base>" (for
  /// example multi-nn) is multi with the option base = <base>.
  GeneratorPtr make(std::string_view name, const MethodOptions& options = {}) const;
  /// The options a registered method reads ("multi-<base>": multi's).
  std::vector<OptionSpec> options(std::string_view name) const;
  /// True if the name is registered.
  bool contains(std::string_view name) const;
  /// Registered names, sorted.
  std::vector<std::string> names() const;
  /// One-line description of a registered name.
  std::string description(std::string_view name) const;

 private:
  struct Entry {
    std::string name;
    std::string description;
    std::vector<OptionSpec> options;
    Factory factory;
  };
  Entry find(std::string_view name) const;
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
  /// The FFT plans of the KDE generators this registry makes (kde.hpp), shared by all of them.
  std::shared_ptr<const FftPlanCache> plans_ = std::make_shared<const FftPlanCache>();
};

/// The classical generators, in a registry nothing can change (a program that adds generators
/// makes its own GeneratorRegistry).
const GeneratorRegistry& builtinGenerators();

/// Convenience: builtinGenerators().make(name, options), a classical generator.
GeneratorPtr makeGenerator(std::string_view name, const MethodOptions& options = {});

}  // namespace obspace
