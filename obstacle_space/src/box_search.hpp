#pragma once
// Internal: box searches on a KDE grid shared by the ilp, expert and optimal generators.

#include <vector>

#include <obspace/obstacle_space/generators.hpp>

namespace obspace::detail {

/// 2-D prefix sums of a grid's weights, for O(1) box masses.
class PrefixSums {
 public:
  explicit PrefixSums(const KdeGrid& grid);
  /// Mass of cells i0..i1 x j0..j1, inclusive.
  double box(int i0, int j0, int i1, int j1) const;

 private:
  int n_;
  std::vector<double> p_;  // (n + 1) x (n + 1)
};

/// The boxes Algorithm 1 passes through, each distinct box once, in growing order.
struct BoxStep {
  int i0, j0, i1, j1;
  double mass;
  int iterations;  // cells taken when this box was first reached
};
std::vector<BoxStep> boxSequence(const KdeGrid& grid);

}  // namespace obspace::detail
