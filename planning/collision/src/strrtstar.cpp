#include <obspace/collision/neighbours.hpp>
#include <obspace/collision/strrtstar.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/tools/config/SelfConfig.h>

namespace obspace::collision {
namespace {

namespace ob = ompl::base;
constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

CornerRule::CornerRule(double acceleration, double margin, Clear clear)
    : acceleration_(acceleration), margin_(margin), clear_(std::move(clear)) {
  if (!(acceleration > 0.0) || !std::isfinite(acceleration) || !(margin >= 0.0) ||
      !std::isfinite(margin) || !clear_)
    throw InvalidInput("corner rule: needs acceleration > 0, margin >= 0 and a clearance check");
}

bool CornerRule::allows(const Point2& a, double ta, const Point2& b, double tb, const Point2& c,
                        double tc) const {
  const double in = tb - ta, out = tc - tb;
  if (!(in > 0.0) || !(out > 0.0))
    return false;
  const double dv = ((c - b) / out - (b - a) / in).norm();
  if (dv <= 1e-9 * (b - a).norm() / in)
    return true;  // a straight continuation
  // The blend takes dv / acceleration seconds, half on each side (flight.cpp's blendCorners).
  if (dv > acceleration_ * std::min(in, out))
    return false;
  const double stray = dv * dv / (8.0 * acceleration_) + margin_;
  return clear_(a, ta, b, tb, stray) && clear_(b, tb, c, tc, stray);
}

ArrivalTimeObjective::ArrivalTimeObjective(const ob::SpaceInformationPtr& si, SpaceTimeView view)
    : ob::OptimizationObjective(si), view_(std::move(view)) {
  description_ = "arrival time";
}

ob::Cost ArrivalTimeObjective::stateCost(const ob::State*) const {
  return identityCost();
}

ob::Cost ArrivalTimeObjective::motionCost(const ob::State* s1, const ob::State* s2) const {
  return ob::Cost(view_.time(s2) - view_.time(s1));
}

// A tree node. In the start tree `arrival` is unused; in the goal tree it is the time of the
// node's root, the arrival time of any path through it.
struct STRRTstar::Motion {
  ob::State* state = nullptr;
  Motion* parent = nullptr;
  double arrival = 0.0;
  std::vector<Motion*> children;  // goal tree only (rewiring moves subtrees)
};

STRRTstar::STRRTstar(const ob::SpaceInformationPtr& si, SpaceTimeView view, SpeedBounds speeds,
                     STRRTstarConfig config)
    : ob::Planner(si, "STRRTstar"),
      view_(std::move(view)),
      speeds_(speeds),
      config_(config),
      best_(kInf),
      bound_(kInf) {
  if (!(speeds.max > speeds.min) || !(speeds.min >= 0.0))
    throw InvalidInput("STRRTstar needs speed bounds 0 <= min < max");
  setRange(config.range);
  setGoalBias(config.goal_bias);
  setNeighbours(config.neighbours);
  setTimeBoundFactor(config.time_bound_factor);
  setTimeBoundGrowth(config.time_bound_growth);
  setBatchSize(config.batch_size);
  if (config_.corners && !view_.plane().straight())
    throw InvalidInput("STRRTstar: a corner rule needs straight motions (not Dubins curves)");
  declareParam<double>("range", this, &STRRTstar::setRange, &STRRTstar::getRange, "0.:1.:10000.");
  declareParam<double>("goal_bias", this, &STRRTstar::setGoalBias, &STRRTstar::getGoalBias,
                       "0.:.05:.95");
  declareParam<unsigned int>("neighbours", this, &STRRTstar::setNeighbours,
                             &STRRTstar::getNeighbours, "1:1:64");
  declareParam<double>("time_bound_factor_initial", this, &STRRTstar::setTimeBoundFactor,
                       &STRRTstar::getTimeBoundFactor, "1.1:.1:100.");
  declareParam<double>("time_bound_factor_increase", this, &STRRTstar::setTimeBoundGrowth,
                       &STRRTstar::getTimeBoundGrowth, "1.1:.1:100.");
  declareParam<unsigned int>("initial_batch_size", this, &STRRTstar::setBatchSize,
                             &STRRTstar::getBatchSize, "1:1:100000");
  declareParam<bool>("rewire_goal_tree", this, &STRRTstar::setRewireGoalTree,
                     &STRRTstar::getRewireGoalTree, "0,1");
  specs_.approximateSolutions = false;
  specs_.optimizingPaths = true;
  specs_.directed = true;
  specs_.canReportIntermediateSolutions = true;
}

STRRTstar::~STRRTstar() {
  freeTrees();
}

void STRRTstar::setSeed(std::uint32_t seed) {
  rng_.setLocalSeed(seed);
}

void STRRTstar::setRange(double range) {
  if (!(range >= 0.0) || !std::isfinite(range))
    throw InvalidInput("STRRTstar range must be >= 0 (0: 20% of the space's extent)");
  config_.range = range;
}

void STRRTstar::setGoalBias(double bias) {
  if (!(bias >= 0.0 && bias < 1.0))
    throw InvalidInput("STRRTstar goal_bias must be in [0, 1)");
  config_.goal_bias = bias;
}

void STRRTstar::setNeighbours(unsigned int k) {
  if (k == 0)
    throw InvalidInput("STRRTstar needs neighbours >= 1");
  config_.neighbours = k;
}

void STRRTstar::setTimeBoundFactor(double factor) {
  if (!(factor > 1.0) || !std::isfinite(factor))
    throw InvalidInput("STRRTstar time_bound_factor_initial must be > 1");
  config_.time_bound_factor = factor;
}

void STRRTstar::setTimeBoundGrowth(double growth) {
  if (!(growth > 1.0) || !std::isfinite(growth))
    throw InvalidInput("STRRTstar time_bound_factor_increase must be > 1");
  config_.time_bound_growth = growth;
}

void STRRTstar::setBatchSize(unsigned int iterations) {
  if (iterations == 0)
    throw InvalidInput("STRRTstar needs initial_batch_size >= 1");
  config_.batch_size = iterations;
}

void STRRTstar::setRewireGoalTree(bool rewire) {
  config_.rewire_goal_tree = rewire;
}

void STRRTstar::setup() {
  ob::Planner::setup();
  ompl::tools::SelfConfig sc(si_, getName());
  sc.configurePlannerRange(config_.range);
  for (Tree* tree : {&start_tree_, &goal_tree_}) {
    tree->reset(makeNeighbours());
    (*tree)->setDistanceFunction(
        [this](const Motion* a, const Motion* b) { return si_->distance(a->state, b->state); });
  }
  objective_ = pdef_ && pdef_->hasOptimizationObjective()
                   ? pdef_->getOptimizationObjective()
                   : std::make_shared<ArrivalTimeObjective>(si_, view_);
}

ompl::NearestNeighbors<STRRTstar::Motion*>* STRRTstar::makeNeighbours() const {
  // Dubins space-time: nearestK exact and sub-linear under a lower bound of Dubins length +
  // w |dt| from position, heading and time (neighbours.hpp; w the compound's time weight), where
  // OMPL's default for a non-metric space scans every node; nearest() stays OMPL's
  // sqrt-approximate one, which costs fewer Dubins distances at these trees' sizes
  // (docs/planning.md). Metric spaces keep OMPL's GNAT (exact); any other space OMPL's default.
  if (const auto* dubins = dynamic_cast<const DubinsSpaceTime*>(si_->getStateSpace().get())) {
    return new SqrtNearestExactK<Motion*, 5>(
        [dubins](Motion* const& m) { return dubinsKey(*dubins, m->state); }, dubinsBound);
  }
  return ompl::tools::SelfConfig::getDefaultNearestNeighbors<Motion*>(this);
}

void STRRTstar::freeTrees() {
  for (Motion* m : all_) {
    si_->freeState(m->state);
    delete m;
  }
  all_.clear();
  if (start_tree_)
    start_tree_->clear();
  if (goal_tree_)
    goal_tree_->clear();
}

void STRRTstar::clear() {
  ob::Planner::clear();
  freeTrees();
  sampler_.reset();
  best_ = bound_ = kInf;
  factor_ = batch_length_ = batch_used_ = 0.0;
  batches_ = 0;
  rewires_ = 0;
  solution_start_ = solution_goal_ = nullptr;
}

double STRRTstar::batchBound() const {
  // The earliest arrival's duration from the start; 0 (a start in the goal) leaves no bound.
  const ob::State* start = all_.front()->state;
  const double duration = arrivalBound(start) - view_.time(start);
  return duration > 0.0 ? view_.time(start) + factor_ * duration : kInf;
}

void STRRTstar::countBatchIteration() {
  if (best_ < kInf || ++batch_used_ < batch_length_)
    return;
  factor_ *= config_.time_bound_growth;
  batch_length_ = static_cast<double>(config_.batch_size) * factor_ / config_.time_bound_factor;
  batch_used_ = 0.0;
  ++batches_;
  bound_ = batchBound();
}

bool STRRTstar::cornerAllowed(const ob::State* a, const ob::State* b, const ob::State* c) const {
  if (!config_.corners || c == nullptr)
    return true;
  if (a == nullptr) {  // b is a root: the start's corner holds only with an approach
    if (!config_.approach || all_.empty() || b != all_.front()->state)
      return true;
    return config_.corners->allows(config_.approach->first, config_.approach->second, view_.xy(b),
                                   view_.time(b), view_.xy(c), view_.time(c));
  }
  return config_.corners->allows(view_.xy(a), view_.time(a), view_.xy(b), view_.time(b),
                                 view_.xy(c), view_.time(c));
}

double STRRTstar::arrivalBound(const ob::State* s) const {
  const auto* goal = pdef_->getGoal()->as<ob::GoalRegion>();
  const double to_go = std::max(0.0, goal->distanceGoal(s) - goal->getThreshold());
  return view_.time(s) + to_go / speeds_.max;
}

bool STRRTstar::sampleInBound(ob::State* state) {
  sampler_->sampleUniform(state);
  const Point2 start = view_.xy(all_.front()->state);
  const double earliest =
      view_.time(all_.front()->state) + (view_.xy(state) - start).norm() / speeds_.max;
  double latest = view_.time(state) + (bound_ - arrivalBound(state));
  if (!std::isfinite(latest))
    latest = std::max(view_.time(state), earliest);
  if (latest < earliest)
    return false;
  if (view_.time(state) < earliest || view_.time(state) > latest) {
    view_.setTime(state, rng_.uniformReal(earliest, latest));
    return si_->satisfiesBounds(state);  // a bound past the space's horizon
  }
  return true;
}

void STRRTstar::addGoalRoot() {
  auto* goal = pdef_->getGoal()->as<ob::GoalSampleableRegion>();
  auto* m = new Motion;
  m->state = si_->allocState();
  all_.push_back(m);
  goal->sampleGoal(m->state);
  const double earliest = arrivalBound(all_.front()->state);
  if (view_.time(m->state) >= bound_) {
    if (!(bound_ > earliest))
      return;
    view_.setTime(m->state, rng_.uniformReal(earliest, bound_));
  }
  if (!si_->isValid(m->state))
    return;
  m->arrival = view_.time(m->state);
  goal_tree_->add(m);
  tryConnect(m, false);
}

STRRTstar::Motion* STRRTstar::extend(bool forward, const ob::State* target) {
  Tree& tree = forward ? start_tree_ : goal_tree_;
  if (tree->size() == 0)
    return nullptr;
  Motion probe;
  probe.state = const_cast<ob::State*>(target);
  Motion* near = tree->nearest(&probe);
  auto* m = new Motion;
  m->state = si_->allocState();
  all_.push_back(m);
  const double d = si_->distance(near->state, target);
  const double range = config_.range > 0.0 ? config_.range : si_->getMaximumExtent() * 0.2;
  si_->getStateSpace()->interpolate(near->state, target, d > range ? range / d : 1.0, m->state);
  return forward ? extendForward(near, m) : extendBackward(near, m);
}

// The motion's time window comes from its planar length and the speed bounds.
STRRTstar::Motion* STRRTstar::extendForward(Motion* near, Motion* m) {
  const double length = view_.plane().length(near->state, m->state);
  const double slow = speeds_.min > 0.0 ? length / speeds_.min : kInf;
  const double tn = view_.time(near->state);
  view_.setTime(m->state, std::clamp(view_.time(m->state), tn + length / speeds_.max, tn + slow));
  if (arrivalBound(m->state) >= bound_ || !si_->checkMotion(near->state, m->state) ||
      !cornerAllowed(near->parent ? near->parent->state : nullptr, near->state, m->state))
    return nullptr;
  m->parent = near;
  start_tree_->add(m);
  return m;
}

// Parent: the reachable neighbour whose root arrives first, else the nearest.
STRRTstar::Motion* STRRTstar::extendBackward(Motion* near, Motion* m) {
  const double length = view_.plane().length(m->state, near->state);
  const double slow = speeds_.min > 0.0 ? length / speeds_.min : kInf;
  const double tn = view_.time(near->state);
  const double t = std::clamp(view_.time(m->state), tn - slow, tn - length / speeds_.max);
  view_.setTime(m->state, t);
  const Point2 start = view_.xy(all_.front()->state);
  if (t < view_.time(all_.front()->state) + (view_.xy(m->state) - start).norm() / speeds_.max ||
      !si_->isValid(m->state))
    return nullptr;
  auto reaches = [&](const Motion* g) {
    return si_->checkMotion(m->state, g->state) &&
           cornerAllowed(m->state, g->state, g->parent ? g->parent->state : nullptr);
  };
  std::vector<Motion*> around;
  goal_tree_->nearestK(m, config_.neighbours, around);
  std::sort(around.begin(), around.end(),
            [](const Motion* a, const Motion* b) { return a->arrival < b->arrival; });
  Motion* parent = nullptr;
  for (Motion* g : around) {
    if (g->arrival >= near->arrival)
      break;
    if (reaches(g)) {
      parent = g;
      break;
    }
  }
  if (parent == nullptr) {
    if (!reaches(near))
      return nullptr;
    parent = near;
  }
  m->parent = parent;
  m->arrival = parent->arrival;
  parent->children.push_back(m);
  goal_tree_->add(m);
  rewireGoalTree(m, around);
  return m;
}

void STRRTstar::rewireGoalTree(Motion* fresh, const std::vector<Motion*>& around) {
  if (!config_.rewire_goal_tree)
    return;
  const ob::State* after = fresh->parent ? fresh->parent->state : nullptr;
  bool moved_solution = false;
  for (Motion* g : around) {
    // A later arrival only (so g is neither fresh's ancestor nor its descendant: both share
    // their arrival), and earlier in time (a goal root never qualifies: its time is its
    // arrival, later than fresh's own).
    if (!(g->arrival > fresh->arrival) || !(view_.time(g->state) < view_.time(fresh->state)))
      continue;
    if (!si_->checkMotion(g->state, fresh->state) || !cornerAllowed(g->state, fresh->state, after))
      continue;
    const bool corners = std::all_of(g->children.begin(), g->children.end(), [&](Motion* c) {
      return cornerAllowed(c->state, g->state, fresh->state);
    });
    if (!corners)
      continue;
    moved_solution = moved_solution || solution_goal_ == g;
    reparent(g, fresh);
    ++rewires_;
  }
  // The solution's goal-tree part may now arrive earlier; its connection's corner at the moved
  // node changed, so the connection is checked again.
  if (solution_goal_ != nullptr && solution_goal_->arrival < best_ &&
      (!moved_solution || connects(solution_start_, solution_goal_)))
    improve(solution_start_, solution_goal_);
}

void STRRTstar::reparent(Motion* node, Motion* parent) {
  if (node->parent != nullptr) {
    auto& siblings = node->parent->children;
    siblings.erase(std::find(siblings.begin(), siblings.end(), node));
  }
  node->parent = parent;
  parent->children.push_back(node);
  std::vector<Motion*> stack{node};
  while (!stack.empty()) {
    Motion* m = stack.back();
    stack.pop_back();
    m->arrival = parent->arrival;
    stack.insert(stack.end(), m->children.begin(), m->children.end());
  }
}

bool STRRTstar::connects(const Motion* from_start, const Motion* to_goal) const {
  const ob::State* before = from_start->parent ? from_start->parent->state : nullptr;
  const ob::State* after = to_goal->parent ? to_goal->parent->state : nullptr;
  return si_->checkMotion(from_start->state, to_goal->state) &&
         cornerAllowed(before, from_start->state, to_goal->state) &&
         cornerAllowed(from_start->state, to_goal->state, after);
}

void STRRTstar::tryConnect(Motion* fresh, bool forward) {
  if (forward) {
    if (pdef_->getGoal()->isSatisfied(fresh->state)) {
      improve(fresh, nullptr);
      return;
    }
    if (directToGoal(fresh))
      return;
    if (goal_tree_->size() == 0)
      return;
    std::vector<Motion*> around;
    goal_tree_->nearestK(fresh, config_.neighbours, around);
    std::sort(around.begin(), around.end(),
              [](const Motion* a, const Motion* b) { return a->arrival < b->arrival; });
    for (Motion* g : around) {
      if (g->arrival >= best_)
        break;
      if (connects(fresh, g)) {
        improve(fresh, g);
        return;
      }
    }
    return;
  }
  if (fresh->arrival >= best_ || start_tree_->size() == 0)
    return;
  std::vector<Motion*> around;
  start_tree_->nearestK(fresh, config_.neighbours, around);
  for (Motion* a : around) {
    if (connects(a, fresh)) {
      improve(a, fresh);
      return;
    }
  }
}

bool STRRTstar::directToGoal(Motion* from) {
  // The earliest arrival from this node: a goal state (its position, heading toward the goal
  // where the space has one) at the time the motion takes at top speed.
  auto* goal = pdef_->getGoal()->as<ob::GoalSampleableRegion>();
  auto* m = new Motion;
  m->state = si_->allocState();
  all_.push_back(m);
  goal->sampleGoal(m->state);
  const Point2 from_xy = view_.xy(from->state), d = view_.xy(m->state) - from_xy;
  try {
    view_.place(m->state, view_.xy(m->state), std::atan2(d.y(), d.x()), view_.time(m->state));
    si_->getStateSpace()->enforceBounds(m->state);  // atan2 may give pi, outside [-pi, pi)
  } catch (const InvalidInput&) {
    // a user's view without place(): keep the sampled goal state's heading
  }
  const double t =
      view_.time(from->state) + view_.plane().length(from->state, m->state) / speeds_.max;
  if (!(t < best_))
    return false;
  view_.setTime(m->state, t);
  if (!si_->satisfiesBounds(m->state) || !si_->checkMotion(from->state, m->state) ||
      !cornerAllowed(from->parent ? from->parent->state : nullptr, from->state, m->state))
    return false;
  m->parent = from;
  start_tree_->add(m);
  improve(m, nullptr);
  return true;
}

void STRRTstar::improve(Motion* from_start, Motion* to_goal) {
  const double arrival = to_goal ? to_goal->arrival : view_.time(from_start->state);
  if (!(arrival < best_))
    return;
  auto path = std::make_shared<ompl::geometric::PathGeometric>(si_);
  std::vector<const Motion*> head;
  for (const Motion* m = from_start; m; m = m->parent)
    head.push_back(m);
  for (auto it = head.rbegin(); it != head.rend(); ++it)
    path->append((*it)->state);
  for (const Motion* m = to_goal; m; m = m->parent)
    path->append(m->state);
  best_ = bound_ = arrival;
  solution_start_ = from_start;
  solution_goal_ = to_goal;
  ob::PlannerSolution solution(path);
  solution.setPlannerName(getName());
  solution.setOptimized(objective_, path->cost(objective_), true);
  pdef_->addSolutionPath(solution);
  prune();
}

void STRRTstar::prune() {
  std::vector<Motion*> start, goal;
  start_tree_->list(start);
  goal_tree_->list(goal);
  start_tree_->clear();
  goal_tree_->clear();
  for (Motion* m : start) {
    if (m->parent == nullptr || arrivalBound(m->state) < best_)
      start_tree_->add(m);
  }
  for (Motion* m : goal) {
    if (m->arrival < best_)
      goal_tree_->add(m);
  }
}

ob::PlannerStatus STRRTstar::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  if (dynamic_cast<ob::GoalSampleableRegion*>(pdef_->getGoal().get()) == nullptr) {
    OMPL_ERROR("%s: the goal must be a sampleable region", getName().c_str());
    return ob::PlannerStatus::INVALID_GOAL;
  }
  while (const ob::State* s = pis_.nextStart()) {
    auto* m = new Motion;
    m->state = si_->cloneState(s);
    all_.insert(all_.begin(), m);
    start_tree_->add(m);
  }
  if (start_tree_->size() == 0) {
    OMPL_ERROR("%s: no valid start state", getName().c_str());
    return ob::PlannerStatus::INVALID_START;
  }
  if (!sampler_)
    sampler_ = si_->allocStateSampler();
  if (factor_ == 0.0) {  // the first batch of a run (clear() resets both)
    factor_ = config_.time_bound_factor;
    batch_length_ = config_.batch_size;
    batches_ = 1;
    bound_ = batchBound();
  }
  ob::State* target = si_->allocState();
  bool forward = true;
  while (!ptc) {
    countBatchIteration();
    if (goal_tree_->size() == 0 || rng_.uniform01() < config_.goal_bias) {
      addGoalRoot();
      continue;
    }
    if (!sampleInBound(target))
      continue;
    if (Motion* fresh = extend(forward, target))
      tryConnect(fresh, forward);
    forward = !forward;
  }
  si_->freeState(target);
  return best_ < kInf ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::TIMEOUT;
}

void STRRTstar::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  std::vector<Motion*> start, goal;
  if (start_tree_)
    start_tree_->list(start);
  if (goal_tree_)
    goal_tree_->list(goal);
  for (const Motion* m : start) {
    if (m->parent == nullptr)
      data.addStartVertex(ob::PlannerDataVertex(m->state));
    else
      data.addEdge(ob::PlannerDataVertex(m->parent->state), ob::PlannerDataVertex(m->state));
  }
  for (const Motion* m : goal) {
    if (m->parent == nullptr)
      data.addGoalVertex(ob::PlannerDataVertex(m->state));
    else
      data.addEdge(ob::PlannerDataVertex(m->state), ob::PlannerDataVertex(m->parent->state));
  }
}

}  // namespace obspace::collision
