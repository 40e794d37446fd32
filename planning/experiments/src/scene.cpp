#include <obspace/experiments/flight.hpp>
#include <obspace/experiments/planners.hpp>
#include <obspace/experiments/risk.hpp>
#include <obspace/experiments/scene.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/scenarios/certify.hpp>
#include <obspace/scenarios/family.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <span>
#include <sstream>
#include <tuple>

#include <yaml-cpp/yaml.h>

namespace obspace::experiments {
namespace {

// Walks one YAML mapping: every key must be read once; leftovers are unknown keys.
class Map {
 public:
  /// allowed: every key this mapping may hold (others are refused at once, before a missing key
  /// is reported, so a misspelt key is named as such).
  Map(const YAML::Node& node, std::string where, const std::string& file,
      std::initializer_list<const char*> allowed)
      : node_(node), where_(std::move(where)), file_(file) {
    if (!node_.IsMap())
      fail(where_.empty() ? "scene" : where_, "must be a mapping");
    std::set<std::string> ok(allowed.begin(), allowed.end());
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar())
        fail(where_.empty() ? "scene" : where_, "has a key that is not a name");
      const std::string k = kv.first.as<std::string>();
      if (!ok.count(k)) {
        std::string list;
        for (const std::string& n : ok)
          list += (list.empty() ? "" : ", ") + n;
        fail(key(k), "unknown key (known here: " + list + ")");
      }
    }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InvalidInput(file_ + ": " + key + ": " + what);
  }

  std::string key(const std::string& k) const { return where_.empty() ? k : where_ + "." + k; }

  bool has(const std::string& k) const { return static_cast<bool>(node_[k]); }

  YAML::Node get(const std::string& k) {
    if (!has(k))
      fail(key(k), "missing (required)");
    return node_[k];
  }

  template <typename T>
  T scalar(const std::string& k) {
    const YAML::Node n = get(k);
    if (!n.IsScalar())
      fail(key(k), "must be a single value");
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      fail(key(k), "'" + n.Scalar() + "' is not a valid " + typeName<T>());
    }
  }

  template <typename T>
  T scalar(const std::string& k, T fallback) {
    return has(k) ? scalar<T>(k) : fallback;
  }

  double number(const std::string& k, double lo, double hi, bool open_lo = false) {
    return check(k, scalar<double>(k), lo, hi, open_lo);
  }
  double number(const std::string& k, double lo, double hi, bool open_lo, double fallback) {
    return has(k) ? number(k, lo, hi, open_lo) : fallback;
  }

  double check(const std::string& k, double v, double lo, double hi, bool open_lo) {
    if (!std::isfinite(v) || v < lo || v > hi || (open_lo && v == lo)) {
      std::ostringstream s;
      s << v << " is out of range " << (open_lo ? "(" : "[") << lo << ", " << hi << "]";
      fail(key(k), s.str());
    }
    return v;
  }

  int integer(const std::string& k, double lo, double hi) {
    const double v = number(k, lo, hi);
    if (v != std::floor(v))
      fail(key(k), "must be a whole number");
    return static_cast<int>(v);
  }

  Point2 point(const std::string& k) {
    const YAML::Node n = get(k);
    if (!n.IsSequence() || n.size() != 2)
      fail(key(k), "must be [x, y]");
    Point2 p;
    for (int i = 0; i < 2; ++i) {
      try {
        p(i) = n[i].as<double>();
      } catch (const YAML::Exception&) {
        fail(key(k), "must be [x, y] numbers");
      }
      if (!std::isfinite(p(i)))
        fail(key(k), "must be finite");
    }
    return p;
  }

  std::pair<double, double> range(const std::string& k) {
    const Point2 p = point(k);
    if (!(p.y() > p.x()))
      fail(key(k), "must be [low, high] with high > low");
    return {p.x(), p.y()};
  }

 private:
  template <typename T>
  static const char* typeName() {
    if constexpr (std::is_same_v<T, double>)
      return "number";
    else if constexpr (std::is_same_v<T, std::string>)
      return "string";
    else if constexpr (std::is_same_v<T, bool>)
      return "boolean (true or false)";
    else
      return "integer";
  }

  YAML::Node node_;
  std::string where_;
  const std::string& file_;
};

// The convex hull of the central share alpha of the obstacle's true positions at scene time t
// (4000 samples; the farthest 1 - alpha by Mahalanobis distance left out), in the world.
ConvexPolygon centralRegion(const scenarios::Instance& instance, const SceneObstacle& o, double t,
                            double alpha) {
  constexpr Eigen::Index kSamples = 4000;
  scenarios::Rng rng(scenarios::streamSeed("scene/overlap", o.instance));
  const PointMatrix s = instance.sampleAt(o.time_offset + t, kSamples, rng);
  const Point2 mean = s.colwise().mean().transpose();
  const PointMatrix c = s.rowwise() - mean.transpose();
  const Eigen::Matrix2d cov = c.transpose() * c / static_cast<double>(kSamples - 1);
  const Eigen::Matrix2d inv = (cov + 1e-12 * Eigen::Matrix2d::Identity()).inverse();
  std::vector<std::pair<double, Eigen::Index>> d;
  for (Eigen::Index i = 0; i < kSamples; ++i) {
    const Point2 v = c.row(i).transpose();
    d.emplace_back(v.dot(inv * v), i);
  }
  const auto keep = static_cast<std::size_t>(std::ceil(alpha * kSamples));
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(keep - 1), d.end());
  const Eigen::Rotation2D<double> rot(o.rotation);
  std::vector<Point2> central;
  for (std::size_t k = 0; k < keep; ++k)
    central.push_back(rot * (Point2(s.row(d[k].second).transpose()) - instance.anchor()) +
                      o.position);
  return ConvexPolygon::convexHull(central);
}

}  // namespace

std::string budgetText(const Scene& s) {
  if (s.plan_iterations > 0)
    return std::to_string(s.plan_iterations) + " iterations";
  std::ostringstream out;
  out << s.plan_time << " s";
  return out.str();
}

std::string plannerMismatch(const Scene& s) {
  if (s.fixedWing() && s.planner == "RRTstar")
    return "RRTstar needs a symmetric state space; Dubins curves are not (use RRTConnect, RRT "
           "or, with moving obstacles, STRRTstar)";
  if (!s.moving() && s.planner == "STRRTstar")
    return "STRRTstar plans in space-time: the scene has no moving obstacle (use RRTConnect or "
           "RRTstar)";
  return "";
}

std::string closedLoopMismatch(const Scene& s) {
  if (!s.closedLoop())
    return "";
  if (!s.moving())
    return "closed loop replans in space-time: the scene has no moving obstacle";
  if (s.risk > 0.0)
    return "closed loop and a risk budget do not combine (closed-loop spaces are uncertified)";
  return leavingMismatch(s);
}

std::string leavingMismatch(const Scene& s) {
  if (!s.leaving())
    return "";
  if (s.closedLoop())
    return "closed loop does not model obstacles that leave (an obstacle has the key leaves)";
  if (s.risk > 0.0)
    return "a risk budget does not model obstacles that leave (an obstacle has the key leaves)";
  return "";
}

std::string cullMismatch(const Scene& s) {
  if (s.spaces.cull == Cull::none)
    return "";
  if (!s.moving())
    return "culling by the reachable region applies to a space-time scene: it has no moving "
           "obstacle";
  if (s.closedLoop())
    return "culling and a closed loop do not combine (a replan cuts spaces at later times)";
  if (s.risk > 0.0)
    return "culling and a risk budget do not combine (its levels scale every space)";
  return "";
}

bool Scene::moving() const {
  return std::any_of(obstacles.begin(), obstacles.end(), [](const SceneObstacle& o) {
    return scenarios::makeFamily(o.family)->moving();
  });
}

std::vector<double> Scene::sliceTimes() const {
  return experiments::sliceTimes(slice, horizon);
}

bool Scene::leaving() const {
  return std::any_of(obstacles.begin(), obstacles.end(),
                     [](const SceneObstacle& o) { return o.leavesEarly(); });
}

std::size_t slicesUntil(const std::vector<double>& times, double leaves) {
  const auto last = std::lower_bound(times.begin(), times.end(), leaves);
  return last == times.end() ? times.size() : static_cast<std::size_t>(last - times.begin()) + 1;
}

GeneratorPtr sceneGenerator(const GeneratorRegistry& registry, const std::string& method,
                            const SceneObstacle& o, const MethodOptions& given) {
  MethodOptions options = given;
  options.context["family"] = o.family;
  if (!o.model.empty())
    options.context["model"] = o.model;
  return registry.make(method, options);
}

GeneratorPtr SceneGenerators::shared(const std::string& method, const SceneObstacle& o,
                                     const MethodOptions& options) {
  GeneratorPtr& g = made_[std::make_tuple(method, o.family, o.model)];
  if (!g)
    g = sceneGenerator(*registry_, method, o, options);
  return g;
}

namespace {

void attachFor(SceneObstacle& o, std::size_t i, const std::string& method,
               const scenarios::Certificate& cert, const Scene& scene, const std::string& where,
               SceneGenerators& generators) {
  const std::string who = (where.empty() ? "obstacles[" + std::to_string(i) + "] (" + o.family +
                                               ", method " + method + ")"
                                         : where) +
                          ": ";
  try {
    cert.requireFamily(o.family);
    cert.requireFor(generators.at(method, o).identity(), o.visible);
    if (!scenarios::makeFamily(o.family)->moving()) {
      cert.scaleAt(scene.alpha, 0.0);
    } else {
      const std::vector<double> all = scene.sliceTimes();
      for (double t : std::span(all).first(slicesUntil(all, o.leaves))) {
        if (!cert.coversLeadTime(leadTime(o, t))) {
          std::ostringstream m;
          m << "at scene time " << t << " s (lead time " << leadTime(o, t)
            << " s) the certificate covers " << cert.leadTimesText()
            << " (certify it with --lead-times)";
          throw InvalidInput(cert.where() + m.str());
        }
        cert.scaleAt(scene.alpha, leadTime(o, t));
      }
    }
  } catch (const InvalidInput& e) {
    throw InvalidInput(scene.path + ": " + who + e.what());
  }
  o.certificates.insert_or_assign(method, cert);
}

}  // namespace

void attachCertificate(SceneObstacle& o, std::size_t i, const std::string& method,
                       const scenarios::Certificate& cert, const Scene& scene,
                       const std::string& where) {
  SceneGenerators generators(scene.registry());
  attachFor(o, i, method, cert, scene, where, generators);
}

std::size_t applyCertificate(Scene& scene, const std::string& path, const std::string& method) {
  const scenarios::Certificate cert = scenarios::loadCertificate(path);
  const std::string m = method.empty() ? cert.method() : method;
  std::size_t applied = 0;
  SceneGenerators generators(scene.registry());
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    if (scene.obstacles[i].family != cert.family)
      continue;
    attachFor(scene.obstacles[i], i, m, cert, scene, "", generators);
    ++applied;
  }
  if (applied == 0)
    throw InvalidInput(path + ": the scene has no " + cert.family + " obstacle to certify");
  return applied;
}

namespace {
Scene parseSceneYaml(const std::string& text, const std::string& path,
                     std::shared_ptr<const GeneratorRegistry> generators);
class Map;
void parseRisk(Map& top, Scene& s);
void parseClosedLoop(Map& top, Scene& s);
}  // namespace

Scene parseScene(const std::string& text, const std::string& path,
                 std::shared_ptr<const GeneratorRegistry> generators) {
  // Every YAML node access above is checked; this net turns any yaml-cpp error that escapes the
  // checks (found by fuzzing: a key that is itself a list) into a message naming the file.
  try {
    return parseSceneYaml(text, path, std::move(generators));
  } catch (const YAML::Exception& e) {
    throw InvalidInput(path + ": not a valid scene (" + e.what() + ")");
  }
}

namespace {
bool insideWorld(const Scene& s, const Point2& p) {
  return p.x() >= s.x0 && p.x() <= s.x1 && p.y() >= s.y0 && p.y() <= s.y1;
}

// ego: {start, goal, speed, separation, acceleration, goal_tolerance, model, ...}.
void parseEgo(Map& top, Scene& s, const std::string& path) {
  Map ego(top.get("ego"), "ego", path,
          {"start", "goal", "speed", "separation", "acceleration", "goal_tolerance", "model",
           "turn_radius", "min_speed", "heading"});
  s.start = ego.point("start");
  s.goal = ego.point("goal");
  if (!insideWorld(s, s.start))
    ego.fail("ego.start", "lies outside the world");
  if (!insideWorld(s, s.goal))
    ego.fail("ego.goal", "lies outside the world");
  s.speed = ego.number("speed", 0.0, 1000.0, true);
  s.separation = ego.number("separation", 0.0, 1e5, true);
  s.acceleration = ego.number("acceleration", 0.0, 1000.0, true);
  s.goal_tolerance = ego.number("goal_tolerance", 0.0, 1e5, true);
  if ((s.goal - s.start).norm() <= s.goal_tolerance)
    ego.fail("ego.goal", "is within goal_tolerance of the start");
  const std::string model = ego.scalar<std::string>("model", "holonomic");
  if (model == "fixed_wing") {
    s.ego_model = EgoModel::fixed_wing;
    s.turn_radius = ego.number("turn_radius", 0.0, 1e5, true);
    s.min_speed = ego.number("min_speed", 0.0, s.speed, true);
    if (s.min_speed >= s.speed)
      ego.fail("ego.min_speed", "must be below ego.speed");
    const Point2 d = s.goal - s.start;
    s.start_heading = ego.number("heading", -360.0, 360.0, false,
                                 std::atan2(d.y(), d.x()) * 180.0 / std::numbers::pi) *
                      std::numbers::pi / 180.0;
  } else if (model == "holonomic") {
    for (const char* k : {"turn_radius", "min_speed", "heading"}) {
      if (ego.has(k))
        ego.fail(std::string("ego.") + k, "applies to ego.model: fixed_wing only");
    }
  } else {
    ego.fail("ego.model", "'" + model + "' is not holonomic or fixed_wing");
  }
}

// time: {horizon, slice, control_step}.
void parseTime(Map& top, Scene& s, const std::string& path) {
  Map time(top.get("time"), "time", path, {"horizon", "slice", "control_step"});
  s.horizon = time.number("horizon", 0.0, 1e5, true);
  s.slice = time.number("slice", 0.0, s.horizon, true);
  // The fixed-wing guidance resolves its lookahead in kLookaheadSteps steps at least: a scene that
  // omits the step gets the largest such step (or 0.05 s when that is smaller).
  const double most =
      s.fixedWing() ? kLookaheadShare * s.planTurnRadius() / s.speed / kLookaheadSteps : 1.0;
  s.control_step = time.number("control_step", 0.0, 1.0, true, std::min(s.control_step, most));
  if (s.horizon / s.slice > 2000.0)
    time.fail("time.slice", "gives more than 2000 slices");
  if (s.fixedWing() && s.control_step > most) {
    std::ostringstream m;
    m << "too coarse for fixed-wing guidance with this turn radius and speed (at most " << most
      << " s)";
    time.fail("time.control_step", m.str());
  }
  if ((s.goal - s.start).norm() - s.goal_tolerance > s.speed * s.horizon)
    top.fail("time.horizon", "too short: the goal cannot be reached at ego.speed");
}

// planner: {name, time | iterations, repetitions, range}, and the top level's episodes.
void parsePlanner(Map& top, Scene& s, const std::string& path) {
  Map planner(top.get("planner"), "planner", path,
              {"name", "time", "iterations", "repetitions", "range"});
  s.planner = planner.scalar<std::string>("name");
  if (const std::string error = unknownPlannerMessage(s.planner); !error.empty())
    planner.fail("planner.name", error);
  if (planner.has("iterations") == planner.has("time"))
    planner.fail("planner",
                 "give one budget: iterations (a count, the same on every machine) or "
                 "time (seconds)");
  if (planner.has("iterations"))
    s.plan_iterations = static_cast<std::uint64_t>(planner.integer("iterations", 1, 1e9));
  else
    s.plan_time = planner.number("time", 0.0, 600.0, true);
  s.repetitions = planner.integer("repetitions", 1, 10000);
  s.plan_range = planner.number("range", 0.0, 1e7, true, 0.0);
  s.episodes = top.integer("episodes", 0, 1e6);
}

// A path in a scene file, relative to the scene's folder.
std::filesystem::path besideScene(const std::string& scene_path, const std::string& file) {
  std::filesystem::path p(file);
  return p.is_relative() ? std::filesystem::path(scene_path).parent_path() / p : p;
}

// obstacles[i].certificates: {method: certificate file}, each attached to obstacle o (index i).
void parseCertificates(Map& m, const std::string& where, SceneObstacle& o, std::size_t i, Scene& s,
                       const std::string& path) {
  const YAML::Node certs = m.get("certificates");
  if (!certs.IsMap())
    m.fail(where + ".certificates", "must map methods to certificate files");
  for (const auto& kv : certs) {
    if (!kv.first.IsScalar())
      m.fail(where + ".certificates", "must map method names to certificate files");
    const std::string method = kv.first.as<std::string>();
    const std::string key = where + ".certificates." + method;
    if (!kv.second.IsScalar())
      m.fail(key, "must be a certificate file");
    // A certificate's messages name the scene, the obstacle and the file.
    scenarios::Certificate cert;
    try {
      cert = scenarios::loadCertificate(besideScene(path, kv.second.as<std::string>()));
    } catch (const InvalidInput& e) {
      m.fail(key, e.what());
    }
    attachCertificate(o, i, method, cert, s, key);
  }
}

// obstacles[i]: {family, instance, position, rotation, time_offset, visible, model, ...}.
SceneObstacle parseObstacle(const YAML::Node& node, std::size_t i, Scene& s,
                            const std::string& path) {
  const std::string where = "obstacles[" + std::to_string(i) + "]";
  Map m(node, where, path,
        {"family", "instance", "position", "rotation", "time_offset", "visible", "model",
         "certificates", "leaves"});
  SceneObstacle o;
  o.family = m.scalar<std::string>("family");
  scenarios::FamilyPtr family;
  try {
    family = scenarios::makeFamily(o.family);
  } catch (const InvalidInput& e) {
    m.fail(where + ".family", e.what());
  }
  const double instance = m.number("instance", 0.0, 1e15);
  if (instance != std::floor(instance))
    m.fail(where + ".instance", "must be a whole number");
  o.instance = static_cast<std::uint64_t>(instance);
  o.position = m.point("position");
  o.rotation = m.number("rotation", -360.0, 360.0, false, 0.0) * std::numbers::pi / 180.0;
  o.visible = m.integer("visible", 10, 100000);
  o.time_offset = m.number("time_offset", 0.0, 1e5, false, 0.0);
  if (m.has("leaves")) {
    if (!family->moving())
      m.fail(where + ".leaves", "applies to a moving family (motion, behavior) only");
    o.leaves = m.number("leaves", 0.0, 1e5, true);
    if (o.leaves >= s.horizon)
      m.fail(where + ".leaves",
             "must be before time.horizon (an obstacle there all the horizon leaves it out)");
  }
  if (m.has("model")) {
    const std::filesystem::path p = besideScene(path, m.scalar<std::string>("model"));
    if (!std::filesystem::is_regular_file(p))
      m.fail(where + ".model", "model file '" + p.string() + "' not found");
    o.model = p.string();
  }
  if (m.has("certificates"))
    parseCertificates(m, where, o, i, s, path);
  if (o.family == "motion" && !(o.time_offset > 0.0))
    m.fail(where + ".time_offset",
           "must be > 0 s for a motion obstacle (at 0 s all its flights are at one point)");
  if (o.family == "behavior" && o.time_offset + (family->moving() ? s.horizon : 0.0) > 150.0)
    m.fail(where + ".time_offset",
           "time_offset + time.horizon must be <= 150 s (the behavior predictor's span)");
  return o;
}

// spaces: {cull, batch}.
void parseSpaces(Map& top, Scene& s, const std::string& path) {
  Map spaces(top.get("spaces"), "spaces", path, {"cull", "batch"});
  const auto cull = spaces.scalar<std::string>("cull", "none");
  if (cull != "none" && cull != "reachable")
    spaces.fail("spaces.cull", "must be none or reachable (got '" + cull + "')");
  s.spaces.cull = cull == "reachable" ? Cull::reachable : Cull::none;
  s.spaces.batch = spaces.scalar<bool>("batch", false);
  s.spaces.given = true;
  if (const std::string why = cullMismatch(s); !why.empty())
    spaces.fail("spaces.cull", why);
}

Scene parseSceneYaml(const std::string& text, const std::string& path,
                     std::shared_ptr<const GeneratorRegistry> generators) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InvalidInput(path + ": not a valid YAML scene (" + e.what() + ")");
  }
  if (!root || root.IsNull())
    throw InvalidInput(path + ": empty scene file");
  Scene s;
  s.path = path;
  s.generators = std::move(generators);  // before the certificates, which check identities
  Map top(root, "", path,
          {"name", "alpha", "world", "ego", "time", "planner", "episodes", "obstacles", "risk",
           "sensor", "replan", "spaces"});
  s.name = top.scalar<std::string>("name");
  s.alpha = top.number("alpha", 0.0, 1.0, true);
  if (s.alpha >= 1.0)
    top.fail("alpha", "must be < 1");
  Map world(top.get("world"), "world", path, {"x", "y"});
  std::tie(s.x0, s.x1) = world.range("x");
  std::tie(s.y0, s.y1) = world.range("y");
  parseEgo(top, s, path);
  parseTime(top, s, path);
  parsePlanner(top, s, path);
  const YAML::Node list = top.get("obstacles");
  if (!list.IsSequence() || list.size() == 0)
    top.fail("obstacles", "must be a non-empty list");
  for (std::size_t i = 0; i < list.size(); ++i)
    s.obstacles.push_back(parseObstacle(list[i], i, s, path));
  if (top.has("risk"))
    parseRisk(top, s);
  parseClosedLoop(top, s);
  if (top.has("spaces"))
    parseSpaces(top, s, path);
  if (const std::string error = plannerMismatch(s); !error.empty())
    top.fail("planner.name", error);
  return s;
}

// sensor: {range, rate, noise} and replan: {period, iterations, particles, window}.
void parseClosedLoop(Map& top, Scene& s) {
  if (top.has("replan") && !top.has("sensor"))
    top.fail("replan", "applies to a closed-loop scene: give sensor as well");
  if (!top.has("sensor"))
    return;
  Map sensor(top.get("sensor"), "sensor", s.path, {"range", "rate", "noise"});
  SensorConfig c;
  c.range = sensor.number("range", 0.0, 1e6, true, c.range);
  c.rate = sensor.number("rate", 0.0, 100.0, true, c.rate);
  c.noise = sensor.number("noise", 0.0, 1e4, true, c.noise);
  s.sensor = c;
  if (top.has("replan")) {
    Map replan(top.get("replan"), "replan", s.path,
               {"period", "iterations", "particles", "window"});
    ReplanConfig& r = s.replan;
    r.period = replan.number("period", 0.0, 1e5, true, r.period);
    if (replan.has("iterations"))
      r.iterations = static_cast<std::uint64_t>(replan.integer("iterations", 1, 1e9));
    if (replan.has("particles"))
      r.particles = replan.integer("particles", 10, 1e6);
    r.window = replan.number("window", 0.0, 1e5, true, r.window);
  }
  if (const std::string why = closedLoopMismatch(s); !why.empty())
    top.fail("sensor", why);
}

// risk: D, or risk: {budget: D, ladder: [levels], rounds: N, certificates: [track certificates]}.
void parseRisk(Map& top, Scene& s) {
  const YAML::Node node = top.get("risk");
  if (node.IsScalar()) {
    s.risk = top.number("risk", 0.0, 1.0, true);
  } else {
    Map risk(node, "risk", s.path, {"budget", "ladder", "rounds", "certificates"});
    s.risk = risk.number("budget", 0.0, 1.0, true);
    s.risk_rounds = risk.has("rounds") ? risk.integer("rounds", 1, 100) : s.risk_rounds;
    if (risk.has("ladder")) {
      const YAML::Node l = risk.get("ladder");
      if (!l.IsSequence() || l.size() == 0)
        risk.fail("risk.ladder", "must be a non-empty list of levels");
      for (std::size_t k = 0; k < l.size(); ++k) {
        double a = 0.0;
        try {
          a = l[k].as<double>();
        } catch (const YAML::Exception&) {
          risk.fail("risk.ladder", "must be numbers");
        }
        if (!(a > 0.0 && a < 1.0) || (k > 0 && !(a > s.risk_ladder.back())))
          risk.fail("risk.ladder", "levels must be in (0, 1) and increasing");
        s.risk_ladder.push_back(a);
      }
    }
    if (risk.has("certificates")) {
      const YAML::Node c = risk.get("certificates");
      if (!c.IsSequence())
        risk.fail("risk.certificates", "must be a list of track certificate files");
      for (const YAML::Node& f : c) {
        if (!f.IsScalar())
          risk.fail("risk.certificates", "must be a list of track certificate files");
        try {
          applyTrackCertificate(s, loadTrackCertificate(besideScene(s.path, f.as<std::string>())));
        } catch (const InvalidInput& e) {
          risk.fail("risk.certificates", e.what());
        }
      }
    }
  }
  if (s.risk >= 1.0)
    top.fail("risk", "the budget must be < 1");
  if (const std::string why = leavingMismatch(s); !why.empty())
    top.fail("risk", why);
}
}  // namespace

namespace {

// An obstacle's own model (`model` key): its accepted counts and its fit on a visible draw of the
// obstacle, placed in the world as the scene places it, at the first slice.
void checkObstacleModel(const Scene& s, std::size_t i) {
  const SceneObstacle& o = s.obstacles[i];
  if (o.model.empty())
    return;
  const std::string where = s.path + ": obstacles[" + std::to_string(i) + "]";
  GeneratorPtr nn;
  try {
    nn = sceneGenerator(s.registry(), "nn", o);
  } catch (const InvalidInput& e) {
    throw InvalidInput(where + ".model: " + e.what());
  }
  const Eigen::Index lo = nn->minSamples(), hi = nn->maxSamples();
  if (o.visible < lo || (hi > 0 && o.visible > hi)) {
    throw InvalidInput(where + ".visible: " + std::to_string(o.visible) + " is outside the " +
                       std::to_string(lo) + " to " + std::to_string(hi) + " samples the model " +
                       o.model + " accepts");
  }
  scenarios::Rng rng(scenarios::streamSeed("scene/fit-check", o.instance));
  const PointMatrix local = o.built->sampleAt(leadTime(o, 0.0), o.visible, rng);
  const Eigen::Matrix2d R = Eigen::Rotation2D<double>(o.rotation).toRotationMatrix();
  PointMatrix world = (local.rowwise() - o.built->anchor().transpose()) * R.transpose();
  world.rowwise() += o.position.transpose();
  try {
    nn->generateSpace(Samples(world), s.alpha);
  } catch (const InvalidInput& e) {
    throw InvalidInput(where + ".model: " + e.what());
  }
}

// Refuses an obstacle whose central alpha region lies within the separation radius of the start
// at t = 0 or of the goal at the horizon. A standing obstacle's region is the same at both times
// (the same seed and distribution), so it is drawn once.
void checkClearOfEndpoints(const Scene& s, std::size_t i) {
  const SceneObstacle& o = s.obstacles[i];
  std::optional<ConvexPolygon> region;
  for (const auto& [what, p, t] : {std::tuple{"start at t = 0", s.start, 0.0},
                                   std::tuple{"goal at the horizon", s.goal, s.horizon}}) {
    if (t > o.leaves)
      continue;  // it has left by the horizon
    if (!region || o.built->moving())
      region = centralRegion(*o.built, o, t, s.alpha);
    const double d = region->distance(p);
    if (d <= s.separation) {
      std::ostringstream msg;
      msg << s.path << ": obstacles[" << i << "]: overlaps the ego's " << what
          << ": the region holding alpha of its positions is " << d
          << " m from it, within the separation radius " << s.separation << " m";
      throw InvalidInput(msg.str());
    }
  }
}

}  // namespace

void buildSceneObstacles(Scene& s) {
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    SceneObstacle& o = s.obstacles[i];
    if (!o.built)
      o.built = scenarios::makeFamily(o.family)->instance(o.instance);
    checkObstacleModel(s, i);
    checkClearOfEndpoints(s, i);
  }
}

Scene loadScene(const std::string& path, std::shared_ptr<const GeneratorRegistry> generators) {
  std::ifstream f(path, std::ios::binary);
  if (!std::filesystem::is_regular_file(path) || !f)
    throw MissingFile(path + ": scene file not found");
  std::ostringstream text;
  text << f.rdbuf();
  Scene s = parseScene(text.str(), path, std::move(generators));
  buildSceneObstacles(s);
  return s;
}

}  // namespace obspace::experiments
