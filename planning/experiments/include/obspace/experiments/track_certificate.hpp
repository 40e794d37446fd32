#pragma once
/// \file
/// Track certificates (docs/planning.md, "Risk budgets"): for one generator (its identity), a
/// sample count, a family and, for a moving family, a tube schedule, the sorted nonconformity
/// scores of K calibration instances, each the largest scale at which one fresh true track of the
/// instance touches the tube built from its own fresh visible samples (a static obstacle: the
/// gauge of one true position). Split conformal: the scaled tube at level a (the
/// ceil((K + 1) a)-th smallest score) is left by a fresh obstacle's true track with probability
/// at most 1 - a, over instance, samples and track.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <obspace/collision/moving_obstacle.hpp>
#include <obspace/obstacle_space/generator.hpp>
#include <obspace/obstacle_space/polygon.hpp>

#include <obspace/experiments/planning_namespace.hpp>

namespace obspace::experiments {

/// [s] Time between the samples of a true track, in flights (realiseTruths) and in track
/// certificates: min(0.5, slice / 2) (0.5 for a static scene's slice of 0).
double trackStep(double slice);

/// Slice times 0, slice, 2 slice, ... up to and including the horizon (the last one the horizon
/// itself), slice > 0.
std::vector<double> sliceTimes(double slice, double horizon);

/// The tubes a moving family's track certificate covers: slices at scene times 0, slice, ...,
/// horizon (Scene::sliceTimes), for an obstacle whose time offset lies in [offset_lo, offset_hi]
/// (each calibration instance draws its offset uniformly there).
struct TrackSchedule {
  double slice = 0.0;                       ///< [s]
  double horizon = 0.0;                     ///< [s]
  double offset_lo = 0.0, offset_hi = 0.0;  ///< [s]
  /// The slice times, as Scene::sliceTimes makes them.
  std::vector<double> sliceTimes() const;
};

struct TrackCertificate {
  Identity identity;  ///< of the generator it was made for
  std::string family;
  Eigen::Index samples = 0;
  double base_alpha = 0.9;    ///< the alpha the generator is asked for (the base space)
  bool family_moves = false;  ///< moving family: schedule applies
  TrackSchedule schedule;
  std::vector<double> scores;  ///< K calibration scores, increasing
  std::uint64_t seed = 0;
  std::string version;     ///< obspace version that made it
  std::string provenance;  ///< JSON object: version, revision, command, seeds, generator
  std::string source;      ///< the file it was read from ("" if made in memory), for messages

  std::string method() const { return identity.method(); }
  std::size_t calibration() const { return scores.size(); }
  /// The highest level with a finite rank: K / (K + 1).
  double maxLevel() const;
  /// The scale of the level-a tube: the ceil((K + 1) a)-th smallest score. Throws InvalidInput
  /// for a outside (0, 1) or above maxLevel() (naming the K it needs).
  double scaleAt(double level) const;
  /// "FILE: " or "".
  std::string where() const { return source.empty() ? "" : source + ": "; }
  /// Throws InvalidInput, one line naming the first key that differs, unless the certificate is
  /// for this generator identity, sample count and family.
  void requireFor(const Identity& generator, Eigen::Index samples, const std::string& family) const;
  /// "" if an obstacle with this time offset in a scene of this slice and horizon is covered
  /// (static families: always), else why not.
  std::string scheduleMismatch(double time_offset, double slice, double horizon) const;
  /// The one sentence a planner can quote (also its JSON's "guarantee").
  std::string guarantee() const;
};

/// The gauge of p in the cross-section at blend f in [0, 1] of the tube from polygon a to
/// polygon b, both scaled about their own centroids: the smallest s >= 0 with p in
/// (1 - f) (c_a + s (a - c_a)) + f (c_b + s (b - c_b)) (Minkowski blend). Exact: the blend's edge
/// normals are a's and b's.
double tubeGauge(const ConvexPolygon& a, const ConvexPolygon& b, double f, const Point2& p);

/// The track's score against an obstacle's tubes: the largest, over the track's samples
/// (positions[j] at times[j], scene time) within [spaces.times.front(), spaces.times.back()], of
/// the smallest tube gauge at that time (multi-part slices: over matchParts's tubes). A static
/// obstacle (one space): the gauge of positions.front(). The scaled tubes contain the track's
/// samples exactly when the scale is at least the score.
double trackScore(const MovingObstacle& spaces, const std::vector<double>& times,
                  const std::vector<Point2>& positions);

std::string trackCertificateJson(const TrackCertificate& certificate);
void saveTrackCertificate(const std::filesystem::path& path, const TrackCertificate& certificate);
/// Reads and checks every field; throws InvalidInput naming the file.
TrackCertificate loadTrackCertificate(const std::filesystem::path& path);

}  // namespace obspace::experiments
