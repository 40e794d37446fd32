#pragma once
/// \file
/// A DubinsStateSpace with its own Dubins solver. Debian's OMPL 1.5.2 computes Dubins paths with
/// asserts left on, and one of them fails for ordinary inputs: it snaps an arc angle within 5e-7
/// rad of 2 pi to 0, so for motions longer than about 4 turning radii whose first or last arc is
/// a hair below zero (a state on the straight part of another's path, which every planner's
/// steering produces) the check `|p sin(alpha + t) + ca - cb| < 2e-6` fails and the process
/// aborts (measured: one abort in about 4e7 random distance() calls; RRT-style planners hit it
/// within seconds). DubinsSpace is a drop-in subclass: distance() and interpolate() use the
/// solver below, which tries all six words and keeps the shortest path whose end, integrated
/// from the start, lands on the goal state, and never aborts.

#include <array>

#include <ompl/base/spaces/DubinsStateSpace.h>

#include <obspace/obstacle_space/polygon.hpp>

#include <obspace/collision/planning_namespace.hpp>

namespace obspace::collision {

/// A Dubins path in units of the turning radius: three segments (L, R or S) and their lengths.
struct DubinsWord {
  enum Turn : int { left = 1, straight = 0, right = -1 };
  std::array<Turn, 3> turns{left, straight, left};
  std::array<double, 3> lengths{0.0, 0.0, 0.0};
  double length() const { return lengths[0] + lengths[1] + lengths[2]; }
};

/// The shortest Dubins path from (0, 0, heading a) to (d, 0, heading b) in units of the turning
/// radius (d >= 0; a, b any angles). Verified by integration; never throws or aborts.
DubinsWord shortestDubins(double d, double a, double b);

/// One Dubins path in metres: its start pose, turning radius and word.
struct DubinsCurve {
  double x = 0.0, y = 0.0, heading = 0.0;  ///< start [m, m, rad]
  double rho = 1.0;                        ///< turning radius [m]
  DubinsWord word;
  double length() const { return rho * word.length(); }  ///< [m]
};

class DubinsSpace : public ompl::base::DubinsStateSpace {
 public:
  explicit DubinsSpace(double turning_radius);
  /// The length [m] of the shortest Dubins path from a to b (directed: b to a may differ).
  double distance(const ompl::base::State* a, const ompl::base::State* b) const override;
  /// The state at fraction t of the length along the shortest path from `from` to `to`.
  void interpolate(const ompl::base::State* from, const ompl::base::State* to, double t,
                   ompl::base::State* state) const override;
  double turningRadius() const { return rho_; }
  /// The shortest path from a to b that distance() measures and interpolate() follows.
  DubinsCurve curve(const ompl::base::State* a, const ompl::base::State* b) const;

 private:
  DubinsWord word(const ompl::base::State* a, const ompl::base::State* b) const;
};

}  // namespace obspace::collision
