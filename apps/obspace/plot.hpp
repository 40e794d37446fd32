#pragma once
// Pictures for people: samples, obstacle spaces and scene geometry drawn with Cairo (PNG or SVG).

#include <string>
#include <utility>
#include <vector>

#include <obspace/experiments/runner.hpp>
#include <obspace/obstacle_space/space.hpp>
#include <obspace/scenarios/family.hpp>

namespace obspace::cli {

struct Picture {
  std::string title;
  PointMatrix truth = PointMatrix(0, 2);    ///< small grey dots (at most 20,000 drawn)
  PointMatrix visible = PointMatrix(0, 2);  ///< enlarged yellow dots
  std::vector<std::pair<std::string, ObstacleSpace>> polygons;  ///< one colour each (all parts)
  scenarios::Sketch sketch;                                     ///< paths, circles, markers
  bool fit_sketch = false;  ///< include the sketch in the view bounds
  std::string footer;  ///< one small line at the bottom (provenance: version, revision, models)
};

/// Writes the picture to a .png or .svg file; throws InvalidInput if it cannot be written.
void drawPicture(const std::string& path, const Picture& picture);

/// Planar scenes: one panel per method with the world, start and goal, the method's obstacle
/// spaces, a few true obstacle tracks and its planned paths. Moving scenes: small multiples, one
/// row per method and one column per snapshot time (four, evenly inside the latest arrival): the
/// spaces at that time, the planned ego's disc and trace coloured by time (legend), and the true
/// obstacle positions of the example flights at that time. footer: one line at the bottom
/// (provenance).
void drawPlanPicture(const std::string& path, const experiments::PlanReport& report,
                     const std::string& footer = "");

}  // namespace obspace::cli
