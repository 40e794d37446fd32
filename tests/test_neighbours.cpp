// LowerBoundNeighbours (neighbours.hpp): exact nearest neighbours under Dubins space-time's
// directed distance, checked against brute force over every element.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>

#include <obspace/collision/neighbours.hpp>
#include <obspace/collision/spacetime.hpp>

namespace obspace::collision {
namespace {

namespace ob = ompl::base;

using Neighbours = LowerBoundNeighbours<ob::State*, 5>;

// Random Dubins space-time states and the structure over them.
struct Fixture {
  std::shared_ptr<DubinsSpaceTime> space =
      std::make_shared<DubinsSpaceTime>(-500, 500, -500, 500, 60, 80.0, 40.0);
  SpaceTimeView view{*space};
  std::vector<ob::State*> states;
  ~Fixture() {
    for (ob::State* s : states)
      space->freeState(s);
  }
  ob::State* random(std::mt19937& rng) {
    std::uniform_real_distribution<double> xy(-500, 500), t(0, 60), h(-std::numbers::pi, 3.0);
    ob::State* s = space->allocState();
    view.place(s, Point2(xy(rng), xy(rng)), h(rng), t(rng));
    states.push_back(s);
    return s;
  }
  double distance(ob::State* a, ob::State* b) const { return space->distance(a, b); }
  std::array<double, 5> key(ob::State* s) const { return dubinsKey(*space, s); }
  Neighbours make() const {
    Neighbours nn([this](ob::State* const& s) { return key(s); }, dubinsBound);
    nn.setDistanceFunction(
        [this](ob::State* const& a, ob::State* const& b) { return distance(a, b); });
    return nn;
  }
};

// The k elements nearest to q by distance(element, q), by scanning all.
std::vector<double> bruteK(const Fixture& f, const std::vector<ob::State*>& all, ob::State* q,
                           std::size_t k) {
  std::vector<double> d;
  for (ob::State* e : all)
    d.push_back(f.distance(e, q));
  std::sort(d.begin(), d.end());
  d.resize(std::min(k, d.size()));
  return d;
}

// Expects nn's k nearest to q to be at the distances a scan of pool finds.
template <class NN>
void expectExactK(const Fixture& f, const NN& nn, const std::vector<ob::State*>& pool, ob::State* q,
                  std::size_t k) {
  std::vector<ob::State*> got;
  nn.nearestK(q, k, got);
  const std::vector<double> want = bruteK(f, pool, q, k);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i)
    EXPECT_DOUBLE_EQ(f.distance(got[i], q), want[i]) << "k " << k << ", neighbour " << i;
}

// The bound is below the distance both ways and at least every key coordinate's difference
// (what the k-d trees' pruning needs), on random pairs and on near pairs with turns.
TEST(Neighbours, DubinsBoundIsALowerBoundAndCoversEachCoordinate) {
  Fixture f;
  std::mt19937 rng(5);
  std::normal_distribution<double> near(0.0, 30.0);
  for (int i = 0; i < 4000; ++i) {
    ob::State* a = f.random(rng);
    ob::State* b = f.random(rng);
    if (i % 2 == 1) {  // b close to a in the plane and in time
      const Point2 p = f.view.xy(a) + Point2(near(rng), near(rng));
      f.view.place(b, p, std::remainder(3.0 * near(rng) / 30.0, 2.0 * std::numbers::pi),
                   std::clamp(f.view.time(a) + near(rng) / 30.0, 0.0, 60.0));
    }
    const auto ka = f.key(a), kb = f.key(b);
    const double bound = dubinsBound(ka, kb);
    EXPECT_LE(bound, f.distance(a, b) + 1e-9) << i;
    EXPECT_LE(bound, f.distance(b, a) + 1e-9) << i;
    for (std::size_t c = 0; c < 5; ++c)
      EXPECT_GE(bound, std::abs(ka[c] - kb[c]) - 1e-12) << i << " " << c;
  }
}

TEST(Neighbours, AnswersEqualBruteForceUnderTheDirectedDistance) {
  Fixture f;
  std::mt19937 rng(11);
  Neighbours nn = f.make();
  std::vector<ob::State*> all;
  for (int n = 0; n < 1500; ++n) {
    all.push_back(f.random(rng));
    nn.add(all.back());
    if (n % 97 != 0)
      continue;
    ob::State* q = f.random(rng);
    for (std::size_t k : {1u, 8u, 40u}) {
      SCOPED_TRACE(n);
      expectExactK(f, nn, all, q, k);
    }
    EXPECT_DOUBLE_EQ(f.distance(nn.nearest(q), q), bruteK(f, all, q, 1)[0]);
    const double r = bruteK(f, all, q, 25).back();
    std::vector<ob::State*> within;
    nn.nearestR(q, r, within);
    EXPECT_EQ(within.size(), std::min<std::size_t>(25, all.size()));
    for (std::size_t i = 1; i < within.size(); ++i)
      EXPECT_LE(f.distance(within[i - 1], q), f.distance(within[i], q));
  }
  EXPECT_EQ(nn.size(), all.size());
}

TEST(Neighbours, RemoveListAndClearKeepTheAnswersExact) {
  Fixture f;
  std::mt19937 rng(3);
  Neighbours nn = f.make();
  std::vector<ob::State*> all;
  for (int n = 0; n < 600; ++n) {
    all.push_back(f.random(rng));
    nn.add(all.back());
  }
  // Remove two thirds (the structure rebuilds itself half way), in a scattered order.
  std::vector<ob::State*> kept;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (i % 3 == 0)
      kept.push_back(all[i]);
    else
      EXPECT_TRUE(nn.remove(all[i]));
  }
  EXPECT_FALSE(nn.remove(all[1]));
  EXPECT_EQ(nn.size(), kept.size());
  std::vector<ob::State*> listed;
  nn.list(listed);
  EXPECT_EQ(listed, kept);  // in the order added
  for (int i = 0; i < 20; ++i) {
    expectExactK(f, nn, kept, f.random(rng), 8);
  }
  nn.clear();
  EXPECT_EQ(nn.size(), 0u);
  std::vector<ob::State*> none;
  nn.nearestK(all[0], 3, none);
  EXPECT_TRUE(none.empty());
  EXPECT_THROW(nn.nearest(all[0]), ompl::Exception);
}

// STRRTstar's structure for Dubins space-time: nearest() answers as OMPL's sqrt-approximate
// structure does (so plans are those of OMPL's default), nearestK() as a scan of every element.
TEST(Neighbours, SqrtNearestExactKAnswersAsOmplsDefaultWithExactK) {
  Fixture f;
  std::mt19937 rng(17);
  SqrtNearestExactK<ob::State*, 5> nn([&f](ob::State* const& s) { return f.key(s); }, dubinsBound);
  ompl::NearestNeighborsSqrtApprox<ob::State*> ompl_default;
  auto distance = [&f](ob::State* const& a, ob::State* const& b) { return f.distance(a, b); };
  nn.setDistanceFunction(distance);
  ompl_default.setDistanceFunction(distance);
  std::vector<ob::State*> all;
  for (int n = 0; n < 800; ++n) {
    all.push_back(f.random(rng));
    nn.add(all.back());
    ompl_default.add(all.back());
    if (n % 50 != 49)
      continue;
    for (int i = 0; i < 5; ++i) {
      ob::State* q = f.random(rng);
      EXPECT_EQ(nn.nearest(q), ompl_default.nearest(q)) << n;
      std::vector<ob::State*> got, want;
      nn.nearestK(q, 8, got);
      ompl_default.nearestK(q, 8, want);
      EXPECT_EQ(got, want) << n;
    }
  }
  std::vector<ob::State*> listed;
  nn.list(listed);
  EXPECT_EQ(listed, all);
  EXPECT_EQ(nn.size(), all.size());
}

}  // namespace
}  // namespace obspace::collision
