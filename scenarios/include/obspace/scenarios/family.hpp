#pragma once
/// \file
/// Uncertain-obstacle families: a family draws instances (an obstacle with its own geometry and
/// parameters) from a seed; an instance draws position samples of its true distribution.

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <obspace/obstacle_space/samples.hpp>

namespace obspace::scenarios {

/// The random generator every family uses. Its output for a given seed is fixed by the standard;
/// the distributions drawn from it are libstdc++'s, so samples are reproducible on one toolchain.
using Rng = std::mt19937_64;

/// SplitMix64 finaliser: a well-mixed 64-bit hash, for deriving independent seed streams.
std::uint64_t mix(std::uint64_t x);

/// A seed for one stream: hashes a domain tag (e.g. "evaluate/truth") with the given numbers, so
/// streams with different tags are independent whatever numbers they are given.
std::uint64_t streamSeed(std::string_view tag, std::uint64_t a, std::uint64_t b = 0,
                         std::uint64_t c = 0);

/// What a picture of an instance draws besides its samples (world frame [m]).
struct Sketch {
  std::vector<std::vector<Point2>> paths;          ///< planned paths, routes, sensor tracks
  std::vector<std::pair<Point2, double>> circles;  ///< (centre, radius): physical obstacles
  std::vector<Point2> markers;                     ///< sensor poses, runway, start points
};

/// One uncertain obstacle: a fixed true position distribution.
///
/// const methods are thread-safe.
class Instance {
 public:
  virtual ~Instance() = default;
  /// n independent position samples of the true distribution [m], drawn from rng.
  virtual PointMatrix sample(Eigen::Index n, Rng& rng) const = 0;
  /// The instance's parameters as a JSON object (for reports and pictures).
  virtual std::string describe() const = 0;
  /// Geometry for pictures.
  virtual Sketch sketch() const = 0;
};

using InstancePtr = std::shared_ptr<const Instance>;

/// A family of uncertain obstacles sharing one kind of uncertainty; instances differ in geometry
/// and parameters within documented ranges (docs/scenarios.md).
class Family {
 public:
  virtual ~Family() = default;
  /// "motion", "behavior" or "sensor".
  virtual std::string_view name() const = 0;
  /// The instance drawn from seed; the same seed gives the same instance.
  virtual InstancePtr instance(std::uint64_t seed) const = 0;
};

using FamilyPtr = std::shared_ptr<const Family>;

/// A family by name; throws InvalidInput naming the known ones.
FamilyPtr makeFamily(std::string_view name);
/// The known family names.
std::vector<std::string> familyNames();

}  // namespace obspace::scenarios
