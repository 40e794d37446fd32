#pragma once
/// \file
/// Exact nearest neighbours for a directed, non-metric distance (Dubins space-time's, for one),
/// in time sub-linear in the number of elements: each element has a key in R^D and a lower bound
/// function of two keys that bounds the distance from below in both directions and is at least
/// each coordinate's difference (so a k-d tree's splitting planes may prune). The keys are
/// indexed in k-d trees; a query visits elements in the trees' order, computes the exact distance
/// only where the bound could beat the k-th best so far, and prunes a subtree whose splitting
/// plane is as far as that k-th best. So every answer is the exact one (ties aside), unlike
/// OMPL's NearestNeighborsSqrtApprox, whose nearest() checks sqrt(n) elements and whose
/// nearestK() is a linear scan.
///
/// For (x, y, heading, t) under Dubins length + w |dt| (dubinsKey, dubinsBound): the key
/// (x, y, rho cos h, rho sin h, w t) and the bound max(|dxy|, |d(rho cos h, rho sin h)|) + w |dt|,
/// since a Dubins curve is no shorter than its chord and turns through at least the heading
/// change, rho |dh| >= the heading chord.
///
/// Insertions follow the logarithmic method (Bentley and Saxe 1980): level i is a static k-d tree
/// of 2^i elements or empty; an insertion merges the full levels below the first empty one into
/// it, so an element is rebuilt O(log n) times and a query searches O(log n) trees. remove()
/// marks an element removed (searches skip it) and rebuilds everything once half are removed.
/// Distances are taken as distance(element, query), as OMPL's structures take them.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/datastructures/NearestNeighbors.h>
#include <ompl/datastructures/NearestNeighborsSqrtApprox.h>
#include <ompl/util/Exception.h>

#include <obspace/collision/spacetime.hpp>

#include <obspace/collision/planning_namespace.hpp>

namespace obspace::collision {

/// The key of a DubinsSpaceTime state: (x, y, rho cos h, rho sin h, w t), rho the turn radius
/// and w the compound's time weight.
inline std::array<double, 5> dubinsKey(const DubinsSpaceTime& space, const ompl::base::State* s) {
  const auto* c = s->as<ompl::base::CompoundState>();
  const auto* pose = c->as<ompl::base::SE2StateSpace::StateType>(0);
  const double t = c->as<ompl::base::RealVectorStateSpace::StateType>(1)->values[0];
  const double rho = space.turnRadius(), w = space.getSubspaceWeight(1);
  return {pose->getX(), pose->getY(), rho * std::cos(pose->getYaw()),
          rho * std::sin(pose->getYaw()), w * t};
}

/// The lower bound of Dubins length + w |dt| between two dubinsKey keys.
inline double dubinsBound(const std::array<double, 5>& a, const std::array<double, 5>& b) {
  const double plane = std::hypot(a[0] - b[0], a[1] - b[1]);
  const double turn = std::hypot(a[2] - b[2], a[3] - b[3]);
  return std::max(plane, turn) + std::abs(a[4] - b[4]);
}

template <class T, std::size_t D>
class LowerBoundNeighbours : public ompl::NearestNeighbors<T> {
 public:
  using Key = std::array<double, D>;
  using Bound = std::function<double(const Key&, const Key&)>;
  /// key(e): the element's point; bound(key(a), key(b)) <= distance(a, b) and distance(b, a),
  /// and >= |key(a)[i] - key(b)[i]| for every i.
  LowerBoundNeighbours(std::function<Key(const T&)> key, Bound bound)
      : key_(std::move(key)), bound_(std::move(bound)) {}

  bool reportsSortedResults() const override { return true; }
  void clear() override {
    items_.clear(), keys_.clear(), removed_.clear(), levels_.clear();
    live_ = 0;
  }
  void add(const T& data) override {
    items_.push_back(data);
    keys_.push_back(key_(data));
    removed_.push_back(0);
    ++live_;
    insert(static_cast<std::uint32_t>(items_.size() - 1));
  }
  bool remove(const T& data) override {
    for (std::size_t i = 0; i < items_.size(); ++i) {
      if (!removed_[i] && items_[i] == data) {
        removed_[i] = 1;
        if (--live_ * 2 < items_.size())
          compact();
        return true;
      }
    }
    return false;
  }
  T nearest(const T& data) const override {
    std::vector<T> one;
    nearestK(data, 1, one);
    if (one.empty())
      throw ompl::Exception("No elements found in nearest neighbors data structure");
    return one.front();
  }
  void nearestK(const T& data, std::size_t k, std::vector<T>& nbh) const override {
    nbh.clear();
    if (k == 0 || live_ == 0)
      return;
    Search s{data, key_(data), k, kInf, {}};
    searchLevels(s);
    finish(s, nbh);
  }
  void nearestR(const T& data, double radius, std::vector<T>& nbh) const override {
    nbh.clear();
    Search s{data, key_(data), std::numeric_limits<std::size_t>::max(), radius, {}};
    searchLevels(s);
    finish(s, nbh);
  }
  std::size_t size() const override { return live_; }
  /// The elements in the order they were added.
  void list(std::vector<T>& data) const override {
    data.clear();
    for (std::size_t i = 0; i < items_.size(); ++i) {
      if (!removed_[i])
        data.push_back(items_[i]);
    }
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  // A static k-d tree over index (implicit: the median of [lo, hi) at its middle, split on
  // axis[middle]); empty when the level holds nothing.
  struct Level {
    std::vector<std::uint32_t> index;
    std::vector<std::uint8_t> axis;
  };
  struct Search {
    const T& query;
    Key key;
    std::size_t k;
    double bound;  // the k-th best distance so far (the radius of nearestR)
    std::priority_queue<std::pair<double, std::uint32_t>> best;  // largest first
  };

  void insert(std::uint32_t fresh) {
    std::vector<std::uint32_t> carry{fresh};
    std::size_t i = 0;
    for (; i < levels_.size() && !levels_[i].index.empty(); ++i) {
      carry.insert(carry.end(), levels_[i].index.begin(), levels_[i].index.end());
      levels_[i] = Level{};
    }
    if (i == levels_.size())
      levels_.emplace_back();
    levels_[i].index = std::move(carry);
    levels_[i].axis.assign(levels_[i].index.size(), 0);
    build(levels_[i], 0, levels_[i].index.size());
  }

  // Rebuilds the levels from the elements not removed, in the order they were added.
  void compact() {
    std::vector<T> keep;
    list(keep);
    clear();
    for (const T& e : keep)
      add(e);
  }

  void build(Level& level, std::size_t lo, std::size_t hi) {
    if (hi - lo <= 1)
      return;
    Key min = keys_[level.index[lo]], max = min;
    for (std::size_t j = lo; j < hi; ++j) {
      for (std::size_t a = 0; a < D; ++a) {
        min[a] = std::min(min[a], keys_[level.index[j]][a]);
        max[a] = std::max(max[a], keys_[level.index[j]][a]);
      }
    }
    std::size_t axis = 0;
    for (std::size_t a = 1; a < D; ++a) {
      if (max[a] - min[a] > max[axis] - min[axis])
        axis = a;
    }
    const std::size_t mid = lo + (hi - lo) / 2;
    std::nth_element(level.index.begin() + lo, level.index.begin() + mid, level.index.begin() + hi,
                     [&](std::uint32_t u, std::uint32_t v) {
                       return keys_[u][axis] < keys_[v][axis] ||
                              (keys_[u][axis] == keys_[v][axis] && u < v);
                     });
    level.axis[mid] = static_cast<std::uint8_t>(axis);
    build(level, lo, mid);
    build(level, mid + 1, hi);
  }

  void visit(Search& s, std::uint32_t e) const {
    if (removed_[e])
      return;
    const bool full = s.best.size() >= s.k;
    if (bound_(keys_[e], s.key) > s.bound)
      return;  // the lower bound already rules it out
    const double d = this->distFun_(items_[e], s.query);
    if (d > s.bound || (full && d >= s.bound))
      return;
    s.best.emplace(d, e);
    if (s.best.size() > s.k)
      s.best.pop();
    if (s.k != std::numeric_limits<std::size_t>::max() && s.best.size() >= s.k)
      s.bound = s.best.top().first;
  }

  // The largest level first: its candidates tighten the bound for the others.
  void searchLevels(Search& s) const {
    for (auto level = levels_.rbegin(); level != levels_.rend(); ++level)
      searchTree(s, *level, 0, level->index.size());
  }

  void searchTree(Search& s, const Level& level, std::size_t lo, std::size_t hi) const {
    if (lo >= hi)
      return;
    const std::size_t mid = lo + (hi - lo) / 2;
    const std::uint32_t e = level.index[mid];
    visit(s, e);
    if (hi - lo == 1)
      return;
    const std::size_t axis = level.axis[mid];
    const double gap = s.key[axis] - keys_[e][axis];
    const bool left_first = gap < 0.0;
    searchTree(s, level, left_first ? lo : mid + 1, left_first ? mid : hi);
    if (std::abs(gap) <= s.bound)
      searchTree(s, level, left_first ? mid + 1 : lo, left_first ? hi : mid);
  }

  void finish(Search& s, std::vector<T>& nbh) const {
    std::vector<std::pair<double, std::uint32_t>> found;
    for (; !s.best.empty(); s.best.pop())
      found.push_back(s.best.top());
    std::sort(found.begin(), found.end());
    for (const auto& [d, e] : found)
      nbh.push_back(items_[e]);
  }

  std::function<Key(const T&)> key_;
  Bound bound_;
  std::vector<T> items_;
  std::vector<Key> keys_;
  std::vector<std::uint8_t> removed_;
  std::vector<Level> levels_;
  std::size_t live_ = 0;
};

/// OMPL's NearestNeighborsSqrtApprox for nearest() (it checks sqrt(n) elements: the same answers
/// as OMPL's default for a non-metric space) and LowerBoundNeighbours for nearestK() and
/// nearestR() (exact and sub-linear where OMPL's scan every element, with the same answers up to
/// ties). On Dubins space-time the exact nearest() costs 2-5x more distances than the
/// approximate one at the tree sizes of the bundled scenes (docs/planning.md), the lower bound
/// being loose for nearby states of different headings.
template <class T, std::size_t D>
class SqrtNearestExactK : public ompl::NearestNeighbors<T> {
 public:
  SqrtNearestExactK(std::function<typename LowerBoundNeighbours<T, D>::Key(const T&)> key,
                    typename LowerBoundNeighbours<T, D>::Bound bound)
      : exact_(std::move(key), std::move(bound)) {}
  void setDistanceFunction(const typename ompl::NearestNeighbors<T>::DistanceFunction& d) override {
    ompl::NearestNeighbors<T>::setDistanceFunction(d);
    approx_.setDistanceFunction(d);
    exact_.setDistanceFunction(d);
  }
  bool reportsSortedResults() const override { return true; }
  void clear() override { approx_.clear(), exact_.clear(); }
  void add(const T& data) override { approx_.add(data), exact_.add(data); }
  bool remove(const T& data) override { return approx_.remove(data) && exact_.remove(data); }
  T nearest(const T& data) const override { return approx_.nearest(data); }
  void nearestK(const T& data, std::size_t k, std::vector<T>& nbh) const override {
    exact_.nearestK(data, k, nbh);
  }
  void nearestR(const T& data, double radius, std::vector<T>& nbh) const override {
    exact_.nearestR(data, radius, nbh);
  }
  std::size_t size() const override { return exact_.size(); }
  void list(std::vector<T>& data) const override { approx_.list(data); }

 private:
  ompl::NearestNeighborsSqrtApprox<T> approx_;
  LowerBoundNeighbours<T, D> exact_;
};

}  // namespace obspace::collision
