#include <obspace/collision/dubins.hpp>
#include <obspace/obstacle_space/error.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace obspace::collision {
namespace {

namespace ob = ompl::base;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

double wrap(double x) {
  const double y = std::fmod(x, kTwoPi);
  return y < 0.0 ? y + kTwoPi : y;
}

// Pose (x, y, heading) in turning-radius units after following the word for length s.
struct Pose {
  double x, y, h;
};
Pose follow(Pose p, const DubinsWord& w, double s) {
  for (int i = 0; i < 3 && s > 0.0; ++i) {
    const double v = std::min(s, w.lengths[i]);
    s -= v;
    if (w.turns[i] == DubinsWord::straight) {
      p.x += v * std::cos(p.h), p.y += v * std::sin(p.h);
    } else {
      const double k = w.turns[i];  // +1 left, -1 right
      p.x += k * (std::sin(p.h + k * v) - std::sin(p.h));
      p.y -= k * (std::cos(p.h + k * v) - std::cos(p.h));
      p.h += k * v;
    }
  }
  return p;
}

// The candidate words of Shkel and Lumelsky's closed forms (both solutions for the CCC words).
std::vector<DubinsWord> candidates(double d, double a, double b) {
  using W = DubinsWord;
  const double sa = std::sin(a), ca = std::cos(a), sb = std::sin(b), cb = std::cos(b);
  const double cab = std::cos(a - b);
  std::vector<W> out;
  auto push = [&](W::Turn t0, W::Turn t1, W::Turn t2, double l0, double l1, double l2) {
    out.push_back(W{{t0, t1, t2}, {wrap(l0), l1, wrap(l2)}});
  };
  if (double q = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb); q >= -1e-12) {  // LSL
    const double th = std::atan2(cb - ca, d + sa - sb);
    push(W::left, W::straight, W::left, th - a, std::sqrt(std::max(q, 0.0)), b - th);
  }
  if (double q = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa); q >= -1e-12) {  // RSR
    const double th = std::atan2(ca - cb, d - sa + sb);
    push(W::right, W::straight, W::right, a - th, std::sqrt(std::max(q, 0.0)), th - b);
  }
  if (double q = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb); q >= -1e-12) {  // LSR
    const double p = std::sqrt(std::max(q, 0.0));
    const double th = std::atan2(-ca - cb, d + sa + sb) - std::atan2(-2.0, p);
    push(W::left, W::straight, W::right, th - a, p, th - b);
  }
  if (double q = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb); q >= -1e-12) {  // RSL
    const double p = std::sqrt(std::max(q, 0.0));
    const double th = std::atan2(ca + cb, d - sa - sb) - std::atan2(2.0, p);
    push(W::right, W::straight, W::left, a - th, p, b - th);
  }
  if (double c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0; std::abs(c) <= 1.0) {
    const double th = std::atan2(ca - cb, d - sa + sb);  // RLR
    for (double p : {std::acos(c), kTwoPi - std::acos(c)}) {
      const double t = wrap(a - th + 0.5 * p);
      push(W::right, W::left, W::right, t, p, a - b - t + p);
    }
  }
  if (double c = (6.0 - d * d + 2.0 * cab - 2.0 * d * (sa - sb)) / 8.0; std::abs(c) <= 1.0) {
    const double th = std::atan2(cb - ca, d + sa - sb);  // LRL
    for (double p : {std::acos(c), kTwoPi - std::acos(c)}) {
      const double t = wrap(-a + th + 0.5 * p);
      push(W::left, W::right, W::left, t, p, b - a - t + p);
    }
  }
  return out;
}

}  // namespace

DubinsWord shortestDubins(double d, double a, double b) {
  // Candidates shortest first (with an arc of a hair below 2 pi also tried as a zero arc: rounding
  // around the start or end heading); the first whose end lands on the goal wins.
  std::vector<DubinsWord> all;
  for (const DubinsWord& w : candidates(d, a, b)) {
    all.push_back(w);
    DubinsWord v = w;
    bool snapped = false;
    for (int i : {0, 2}) {
      if (v.lengths[i] > kTwoPi - 1e-9)
        v.lengths[i] = 0.0, snapped = true;
    }
    if (snapped)
      all.push_back(v);
  }
  std::sort(all.begin(), all.end(),
            [](const DubinsWord& x, const DubinsWord& y) { return x.length() < y.length(); });
  const double tol = 1e-7 * std::max(1.0, d);
  DubinsWord best;
  double best_length = std::numeric_limits<double>::infinity();
  for (const DubinsWord& c : all) {
    const Pose end = follow({0.0, 0.0, a}, c, c.length());
    if (std::hypot(end.x - d, end.y) <= tol &&
        std::abs(std::remainder(end.h - b, kTwoPi)) <= 1e-7) {
      best = c;
      best_length = c.length();
      break;
    }
  }
  if (!std::isfinite(best_length)) {
    // No closed form verified (not expected): turn toward the goal, fly straight, turn.
    best = DubinsWord{{DubinsWord::left, DubinsWord::straight, DubinsWord::left},
                      {wrap(-a), d, wrap(b)}};
  }
  return best;
}

DubinsSpace::DubinsSpace(double turning_radius) : ob::DubinsStateSpace(turning_radius, false) {
  if (!(turning_radius > 0.0) || !std::isfinite(turning_radius))
    throw InvalidInput("Dubins turning radius must be > 0");
  setName("Dubins" + getName());
}

DubinsWord DubinsSpace::word(const ob::State* a, const ob::State* b) const {
  const auto* s1 = a->as<StateType>();
  const auto* s2 = b->as<StateType>();
  // A motion check asks for the same pair's word several times (its length, then its pieces):
  // each thread keeps its last answer (a pure memo: the same inputs give the same word).
  thread_local struct {
    std::array<double, 7> key{};
    DubinsWord word;
    bool valid = false;
  } last;
  const std::array<double, 7> key{s1->getX(), s1->getY(),   s1->getYaw(), s2->getX(),
                                  s2->getY(), s2->getYaw(), rho_};
  if (last.valid && last.key == key)
    return last.word;
  const double dx = s2->getX() - s1->getX(), dy = s2->getY() - s1->getY();
  const double th = std::atan2(dy, dx);
  last.word = shortestDubins(std::hypot(dx, dy) / rho_, s1->getYaw() - th, s2->getYaw() - th);
  last.key = key;
  last.valid = true;
  return last.word;
}

DubinsCurve DubinsSpace::curve(const ob::State* a, const ob::State* b) const {
  const auto* s = a->as<StateType>();
  return {s->getX(), s->getY(), s->getYaw(), rho_, word(a, b)};
}

double DubinsSpace::distance(const ob::State* a, const ob::State* b) const {
  return rho_ * word(a, b).length();
}

void DubinsSpace::interpolate(const ob::State* from, const ob::State* to, double t,
                              ob::State* state) const {
  if (t >= 1.0) {
    copyState(state, to);
    return;
  }
  if (t <= 0.0) {
    copyState(state, from);
    return;
  }
  const DubinsWord w = word(from, to);
  const auto* s = from->as<StateType>();
  const Pose p = follow({0.0, 0.0, s->getYaw()}, w, t * w.length());
  auto* out = state->as<StateType>();
  out->setXY(s->getX() + rho_ * p.x, s->getY() + rho_ * p.y);
  out->setYaw(p.h);
  getSubspace(1)->enforceBounds(out->as<ob::SO2StateSpace::StateType>(1));  // into [-pi, pi)
}

}  // namespace obspace::collision
