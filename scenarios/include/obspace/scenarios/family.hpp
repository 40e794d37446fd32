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

/// One uncertain obstacle: a fixed true position distribution at the instance's horizon, and for
/// moving obstacles the distribution at other times and whole realisations over time.
///
/// Time t [s] counts from the instance's own origin (the motion obstacle's start, the behavior
/// family's nominal take-off). const methods are thread-safe.
class Instance {
 public:
  virtual ~Instance() = default;
  /// n independent position samples of the true distribution [m], drawn from rng.
  virtual PointMatrix sample(Eigen::Index n, Rng& rng) const = 0;
  /// True if the position distribution changes with time (motion, behavior); false for static
  /// obstacles (sensor), whose sampleAt() and realise() ignore the time.
  virtual bool moving() const { return false; }
  /// n position samples of the distribution at time t [s] (what a predictor gives for t).
  /// Static obstacles: sample(). Throws InvalidInput for a time the instance cannot serve.
  virtual PointMatrix sampleAt(double t, Eigen::Index n, Rng& rng) const;
  /// n independent true realisations of the obstacle over time: result[k] row i is realisation i
  /// at times[k] [m]. A realisation is one draw of the physical uncertainty (a whole flight, a
  /// whole departure; for a static obstacle one position held at every time). times must be
  /// non-decreasing and >= 0.
  virtual std::vector<PointMatrix> realise(const std::vector<double>& times, Eigen::Index n,
                                           Rng& rng) const;
  /// The point a scene places (moves to its position) [m]: the instance's origin by default, the
  /// pair's midpoint for a sensor obstacle.
  virtual Point2 anchor() const { return Point2::Zero(); }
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
  /// True if the family's instances move (Instance::moving()).
  virtual bool moving() const = 0;
};

using FamilyPtr = std::shared_ptr<const Family>;

/// A family by name; throws InvalidInput naming the known ones.
FamilyPtr makeFamily(std::string_view name);
/// The known family names.
std::vector<std::string> familyNames();

}  // namespace obspace::scenarios
