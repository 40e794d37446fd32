#pragma once
/// \file
/// The oracle reference (docs/results.md, "The oracle"): the smallest region of one or a few
/// convex parts that a search finds holding a share alpha of a distribution known through many
/// samples of it (the truth). A yardstick for the methods that see 100 samples, not a method: it
/// is fitted to the very samples its share is counted on, needs thousands of them, and is never
/// certified.

#include <string>
#include <vector>

#include <obspace/obstacle_space/generators.hpp>
#include <obspace/obstacle_space/kde.hpp>
#include <obspace/obstacle_space/options.hpp>
#include <obspace/obstacle_space/samples.hpp>
#include <obspace/obstacle_space/space.hpp>

namespace obspace {

/// Settings of the oracle search; every field has a documented default.
struct OracleOptions {
  /// The density whose highest-density regions are searched, on a grid in the truth's principal
  /// axes: finer than the generators' 128 cells, since the truth has thousands of samples.
  KdeOptions kde{256};
  /// Bandwidths tried, as factors on kde's: Scott's bandwidth comes from the whole covariance, so
  /// it smears far-apart modes along the line between them; a narrower one keeps each mode its
  /// own size (with thousands of samples the narrower density is still smooth enough).
  std::vector<double> bandwidth_scales{1.0, 0.5, 0.25, 0.125};
  /// Highest-density levels tried: alpha, then down to alpha / 2 in equal steps. The hull of a
  /// non-convex region at a lower level, scaled up to alpha, can be smaller than the hull at
  /// alpha (a banana's chord).
  int levels = 11;
  int max_parts = 3;            ///< multi-part: most components of a level's region kept as parts
  OptimalOptions optimal = {};  ///< the parallelogram candidate (optimal on the truth)
};

/// Throws InvalidInput unless the options are in range.
void validate(const OracleOptions& options);

/// Fewest truth samples the oracle accepts: below this its own sampling noise is not small.
inline constexpr Eigen::Index kOracleMinSamples = 1000;

/// What the oracle found, and the numbers that say how.
struct OracleRegion {
  ObstacleSpace space;           ///< holds ceil(alpha n) of the n truth samples, no more
  std::string source;            ///< "hdr" (a highest-density region's hull) or "parallelogram"
  double level = 0.0;            ///< hdr: the level whose region's hull was scaled to alpha
  double bandwidth_scale = 0.0;  ///< hdr: the bandwidth factor of the density it came from
  /// [m^2] the alpha highest-density region (not convex) of the KDE at kde's own bandwidth
  double hdr_area = 0.0;
  double hdr_hull_area = 0.0;       ///< [m^2] its hull before scaling: the KDE's own inflation
  double parallelogram_area = 0.0;  ///< [m^2] optimal on the truth, scaled to hold alpha
};

/// The single- and the multi-part oracle of one truth and alpha.
struct OracleRegions {
  OracleRegion single;  ///< one convex part
  OracleRegion multi;   ///< up to max_parts parts; never larger than single
};

/// The oracles of the truth samples at alpha. Candidates, each scaled about its parts' centroids
/// (ObstacleSpace::scaled) until it holds exactly ceil(alpha n) of the n samples:
///  - for each bandwidth and level, the convex hull of the KDE's highest-density region holding
///    that mass (cells densest first, their corners);
///  - the optimal parallelogram on the truth (OptimalGenerator);
///  - multi-part only: for each of those regions, the hulls of the 2..max_parts heaviest
///  4-connected
///    components of that region, as one space of several parts.
/// Each oracle is its smallest candidate by area. Throws InvalidInput for alpha outside (0, 1),
/// bad options or fewer than kOracleMinSamples samples.
OracleRegions oracleRegions(const Samples& truth, double alpha, const OracleOptions& options = {});

/// The oracle's settings as an identity ("oracle" or "multi-oracle").
Identity oracleIdentity(bool multi_part, const OracleOptions& options = {});

/// The space scaled about its parts' centroids to hold exactly ceil(alpha n) of the n points:
/// the scale is that order statistic of the points' gauges.
ObstacleSpace scaledToShare(const ObstacleSpace& space, const PointMatrix& points, double alpha);

}  // namespace obspace
