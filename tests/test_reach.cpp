// Spaces at scale (scene key spaces): culling by the reachable region (reach.hpp) — the region
// holds every state of a plan, a culled field answers as the full one wherever a plan can be, a
// culled scene's plans are free in the field of every slice — and batched nn spaces, which equal
// one-at-a-time ones up to rounding.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include <obspace/collision/spacetime.hpp>
#include <obspace/experiments/problem.hpp>
#include <obspace/experiments/reach.hpp>
#include <obspace/experiments/runner.hpp>
#include <obspace/experiments/scene.hpp>
#include <obspace/learned/nn.hpp>
#include <obspace/obstacle_space/error.hpp>

#include "learned_runtime.hpp"
#include "scene_runtime.hpp"
#include "test_util.hpp"

namespace obspace::experiments {
namespace {

// motion_crossing (holonomic or fixed-wing) with a small budget: two runs, 2 flights each.
std::string crossing(const std::string& model, const std::string& extra) {
  return test::crossingScene(model, extra, 2, 2);
}

Scene loaded(const std::string& text) {
  Scene s = test::parseScene(text, "reach.yaml");
  buildSceneObstacles(s);
  return s;
}

// A random plan of the scene's ego: from the start at time 0, legs at most at top speed, ending
// at the goal by the horizon (states every second).
std::vector<std::pair<Point2, double>> randomPlan(const Scene& s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double straight = (s.goal - s.start).norm() / s.speed;
  const double arrival = straight + u(rng) * (s.horizon - straight);
  // A detour through a random point the ego can still reach the goal from by the arrival time.
  const double mid_t = arrival * (0.2 + 0.6 * u(rng));
  Point2 mid;
  do {
    mid = Point2(s.x0 + u(rng) * (s.x1 - s.x0), s.y0 + u(rng) * (s.y1 - s.y0));
  } while ((mid - s.start).norm() > s.speed * mid_t ||
           (s.goal - mid).norm() > s.speed * (arrival - mid_t));
  std::vector<std::pair<Point2, double>> out;
  for (double t = 0.0; t <= arrival; t += 1.0) {
    const Point2 p = t <= mid_t ? s.start + (mid - s.start) * (t / mid_t)
                                : mid + (s.goal - mid) * ((t - mid_t) / (arrival - mid_t));
    out.emplace_back(p, t);
  }
  return out;
}

TEST(Reach, TheRegionMeetsEveryStateOfAPlanAndNotFarBoxes) {
  const Scene s = loaded(crossing("holonomic", ""));
  const ReachableRegion region(s);
  std::mt19937_64 rng(3);
  for (int n = 0; n < 200; ++n) {
    for (const auto& [p, t] : randomPlan(s, rng))
      ASSERT_TRUE(region.meets({p, p}, t, t)) << p.transpose() << " at " << t;
  }
  // Beyond the start's reach early on, and beyond the goal's reach late.
  const Point2 east(800.0, 0.0);
  EXPECT_FALSE(region.meets({east, east}, 0.0, 5.0));
  EXPECT_TRUE(region.meets({east, east}, 60.0, 65.0));
  const Point2 west(-800.0, 0.0);
  EXPECT_TRUE(region.meets({west, west}, 0.0, 5.0));
  EXPECT_FALSE(region.meets({west, west}, 67.0, 70.0));
  // A static box off the ellipse of the whole horizon (40 m/s x 70 s = 2800 m of path).
  const Point2 far(0.0, 1400.0);
  EXPECT_FALSE(region.meets({far, far}, 0.0, s.horizon));
}

TEST(Reach, BoundsGrowBySideAndScaleAndSlicesFollowTheirTubes) {
  PointMatrix m(3, 2);
  m << 0.0, 0.0, 4.0, 1.0, 2.0, 2.0;
  const Box b = spaceBound(m, 1.0);
  EXPECT_DOUBLE_EQ(b.lo.x(), -4.0);
  EXPECT_DOUBLE_EQ(b.hi.y(), 6.0);
  EXPECT_DOUBLE_EQ(spaceBound(m, 2.0).hi.x(), 12.0);
  EXPECT_DOUBLE_EQ(spaceBound(m, 0.5).hi.x(), 8.0);  // never below the samples' own side
  EXPECT_TRUE(b.contains(boundingBox(placeholderSpace(b).hull())));
  EXPECT_DOUBLE_EQ(b.distance(Point2(8.0, 6.0)), 0.0);
  EXPECT_DOUBLE_EQ(b.distance(Point2(11.0, 10.0)), 5.0);

  const Scene s = loaded(crossing("holonomic", ""));
  const ReachableRegion region(s);
  // A box that sits east at every slice: reachable only late, and each slice next to a
  // reachable tube is kept.
  const Box east{{790.0, -10.0}, {810.0, 10.0}};
  const std::vector<double> times{0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0};
  const std::vector<bool> keep =
      slicesToGenerate(std::vector<Box>(times.size(), east), times, region);
  for (std::size_t k = 0; k + 1 < times.size(); ++k) {
    const bool tube = region.meets(east, times[k], times[k + 1]);
    if (tube) {
      EXPECT_TRUE(keep[k] && keep[k + 1]) << k;
    }
    const bool before = k > 0 && region.meets(east, times[k - 1], times[k]);
    EXPECT_EQ(keep[k], tube || before) << k;
  }
  EXPECT_FALSE(keep.front());
  EXPECT_TRUE(keep.back());
  EXPECT_THROW(slicesToGenerate({east}, {0.0, 1.0}, region), InvalidInput);
}

TEST(Reach, SceneKeyParsesAndIsRefusedWhereItDoesNotApply) {
  EXPECT_EQ(
      test::parseScene(crossing("holonomic", "spaces: {cull: reachable}\n"), "a.yaml").spaces.cull,
      Cull::reachable);
  EXPECT_EQ(test::parseScene(crossing("holonomic", "spaces: {cull: none}\n"), "a.yaml").spaces.cull,
            Cull::none);
  EXPECT_EQ(test::parseScene(crossing("holonomic", ""), "a.yaml").spaces.cull, Cull::none);
  auto refused = [](const std::string& text, const std::string& words) {
    try {
      test::parseScene(text, "a.yaml");
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "accepted: " << words;
  };
  refused(crossing("holonomic", "spaces: {cull: nearby}\n"), "must be none or reachable");
  refused(crossing("holonomic", "spaces: {batch: maybe}\n"), "boolean");
  const Scene batched =
      test::parseScene(crossing("holonomic", "spaces: {batch: true}\n"), "a.yaml");
  EXPECT_TRUE(batched.spaces.batch);
  EXPECT_TRUE(batched.spaces.given);
  EXPECT_EQ(batched.spaces.cull, Cull::none);
  EXPECT_FALSE(test::parseScene(crossing("holonomic", ""), "a.yaml").spaces.given);
  refused(crossing("holonomic", "spaces: {cull: reachable, lazy: true}\n"), "unknown key");
  refused(crossing("holonomic", "spaces: {cull: reachable}\nsensor: {}\n"), "closed loop");
  refused(crossing("holonomic", "spaces: {cull: reachable}\nrisk: 0.1\n"), "risk budget");
  std::string planar = crossing("holonomic", "spaces: {cull: reachable}\n");
  planar = planar.substr(0, planar.find("obstacles:\n")) +
           "obstacles:\n  - {family: sensor, instance: 3, position: [0, 300], visible: 100}\n";
  planar.replace(planar.find("STRRTstar"), 9, "RRTConnect");
  refused(planar, "no moving obstacle");
}

// Random moving obstacles over a 2 km world and the ego's region: a field of the culled slices
// (placeholders elsewhere) answers every state and motion of a plan as the full field does.
TEST(Reach, ACulledFieldAnswersAsTheFullOneOnEveryPlan) {
  const Scene s = loaded(crossing("holonomic", ""));
  const ReachableRegion region(s);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> times;
  for (double t = 0.0; t <= s.horizon; t += 5.0)
    times.push_back(t);
  std::vector<MovingObstacle> full, culled;
  std::size_t dropped = 0;
  for (int n = 0; n < 600; ++n) {
    const Point2 p0(1400.0 * u(rng), 1400.0 * u(rng));
    const Point2 v(40.0 * u(rng), 40.0 * u(rng));
    MovingObstacle f, c;
    std::vector<Box> bounds;
    for (double t : times) {
      const Point2 centre = p0 + v * t;
      const double r = 5.0 + 0.2 * t;
      PointMatrix samples(4, 2);
      samples << centre.x() - r, centre.y(), centre.x() + r, centre.y(), centre.x(), centre.y() - r,
          centre.x(), centre.y() + r;
      bounds.push_back(spaceBound(samples, 1.0));
      f.times.push_back(t);
      const Box& o = bounds.back();  // a space as large as its bound allows
      f.spaces.push_back(ObstacleSpace(
          ConvexPolygon({o.lo, Point2(o.hi.x(), o.lo.y()), o.hi, Point2(o.lo.x(), o.hi.y())})));
    }
    const std::vector<bool> keep = slicesToGenerate(bounds, times, region);
    c.times = f.times;
    for (std::size_t k = 0; k < times.size(); ++k) {
      ASSERT_TRUE(bounds[k].contains(boundingBox(f.spaces[k].hull())));
      c.spaces.push_back(keep[k] ? f.spaces[k] : placeholderSpace(bounds[k]));
      dropped += keep[k] ? 0 : 1;
    }
    full.push_back(f);
    culled.push_back(c);
  }
  ASSERT_GT(dropped, full.size());  // the region leaves out some slices
  const double radius = s.separation * (1.0 + kTrackingLimit);
  const SpaceTimeField a(full, radius, s.speed, s.horizon), b(culled, radius, s.speed, s.horizon);
  int blocked = 0;
  for (int n = 0; n < 600; ++n) {
    // Random detours, and rays at top speed from the start (on the region's edge) for as long as
    // the goal stays reachable.
    std::vector<std::pair<Point2, double>> plan;
    if (n % 2 == 0) {
      plan = randomPlan(s, rng);
    } else {
      const double a = 3.14159265358979 * u(rng);
      const Point2 dir(std::cos(a), std::sin(a));
      for (double t = 0.0;; t += 0.5) {
        const Point2 p = s.start + s.speed * t * dir;
        if ((s.goal - p).norm() > s.speed * (s.horizon - t))
          break;
        plan.emplace_back(p, t);
      }
    }
    for (std::size_t k = 0; k < plan.size(); ++k) {
      const auto& [p, t] = plan[k];
      ASSERT_EQ(a.isFree(p, t), b.isFree(p, t)) << p.transpose() << " at " << t;
      blocked += a.isFree(p, t) ? 0 : 1;
      if (k > 0) {
        const auto& [q, tq] = plan[k - 1];
        ASSERT_EQ(a.isSegmentFree(q, tq, p, t), b.isSegmentFree(q, tq, p, t));
      }
    }
  }
  EXPECT_GT(blocked, 0);  // the plans do meet obstacles
}

// A culled scene plans end to end: slices are left out, and every solved plan is free in the
// field of every slice (the same spaces generated without culling).
TEST(Reach, ACulledScenesPlansAreFreeInTheFullField) {
  for (const std::string model : {"holonomic", "fixed_wing"}) {
    const Scene s = loaded(crossing(model, "spaces: {cull: reachable}\n"));
    PlanOptions opt;
    opt.methods = {"gauss"};
    const PlanReport r = runScene(s, opt);
    const MethodResult& row = r.rows.at(0);
    EXPECT_GT(row.culled, 0U) << model;
    EXPECT_LT(row.culled, row.slices) << model;
    ASSERT_GT(row.solved, 0) << model;

    const std::vector<PlacedObstacle> obstacles = placeObstacles(s);
    const GeneratorSet generators(builtinGenerators(), {"gauss"}, obstacles, s.path);
    const MethodResult all = buildSpaces("gauss", generators, 0, r.visible, r.times, s.alpha);
    EXPECT_EQ(all.culled, 0U);
    Scene plain = s;
    plain.spaces.cull = Cull::none;
    const auto problem = makePlanningProblem(plain, {all.spaces});
    problem->useField(0);
    for (const std::vector<Waypoint>& plan : row.paths)
      EXPECT_TRUE(problem->pathFree(plan, 0.0)) << model;
    // The generated slices are the same spaces.
    for (std::size_t i = 0; i < all.spaces.size(); ++i) {
      for (std::size_t k = 0; k < all.spaces[i].spaces.size(); ++k) {
        const double area = row.spaces[i].spaces[k].area();
        if (area > 1e-3) {
          EXPECT_DOUBLE_EQ(area, all.spaces[i].spaces[k].area());
        }
      }
    }
  }
}

// Batched spaces: nn's equal its one-at-a-time spaces up to rounding, in every slice, on any
// thread count; a generator that does not batch (gauss) gives the same spaces exactly.
TEST(Reach, BatchedSpacesEqualOneAtATimeSpaces) {
  const Scene s = loaded(crossing("holonomic", ""));
  const std::vector<PlacedObstacle> obstacles = placeObstacles(s);
  const GeneratorSet generators(test::generators(), {"nn", "gauss"}, obstacles, s.path);
  const std::vector<double> times = s.sliceTimes();
  const auto visible = drawVisible(obstacles, times, 1);
  for (std::size_t m = 0; m < 2; ++m) {
    const MethodResult one = buildSpaces("x", generators, m, visible, times, s.alpha, 1);
    const MethodResult many =
        buildSpaces("x", generators, m, visible, times, s.alpha, 2, nullptr, true);
    ASSERT_EQ(one.spaces.size(), many.spaces.size());
    for (std::size_t i = 0; i < one.spaces.size(); ++i) {
      ASSERT_EQ(one.spaces[i].spaces.size(), many.spaces[i].spaces.size());
      for (std::size_t k = 0; k < one.spaces[i].spaces.size(); ++k) {
        const double a = one.spaces[i].spaces[k].area(), b = many.spaces[i].spaces[k].area();
        if (m == 0) {
          EXPECT_NEAR(b, a, 1e-6 * a) << i << " " << k;
        } else {
          EXPECT_EQ(b, a) << i << " " << k;
        }
      }
    }
  }
}

}  // namespace
}  // namespace obspace::experiments
