#include "box_search.hpp"

#include <algorithm>
#include <limits>

#include <obspace/obstacle_space/error.hpp>

namespace obspace {
namespace detail {

PrefixSums::PrefixSums(const KdeGrid& grid) : n_(grid.size()) {
  const std::size_t m = static_cast<std::size_t>(n_) + 1;
  p_.assign(m * m, 0.0);
  for (int i = 0; i < n_; ++i) {
    double row = 0.0;
    for (int j = 0; j < n_; ++j) {
      row += grid.weight(i, j);
      p_[(i + 1) * m + j + 1] = p_[i * m + j + 1] + row;
    }
  }
}

double PrefixSums::box(int i0, int j0, int i1, int j1) const {
  const std::size_t m = static_cast<std::size_t>(n_) + 1;
  return p_[(i1 + 1) * m + j1 + 1] - p_[i0 * m + j1 + 1] - p_[(i1 + 1) * m + j0] + p_[i0 * m + j0];
}

std::vector<BoxStep> boxSequence(const KdeGrid& grid) {
  const int n = grid.size();
  const PrefixSums sums(grid);
  const std::vector<int> order = grid.cellsByWeight();
  std::vector<BoxStep> steps;
  int i0 = order[0] / n, i1 = i0, j0 = order[0] % n, j1 = j0;
  steps.push_back({i0, j0, i1, j1, sums.box(i0, j0, i1, j1), 1});
  for (std::size_t k = 1; k < order.size(); ++k) {
    const int i = order[k] / n, j = order[k] % n;
    if (i >= i0 && i <= i1 && j >= j0 && j <= j1)
      continue;  // already inside: box unchanged
    i0 = std::min(i0, i);
    i1 = std::max(i1, i);
    j0 = std::min(j0, j);
    j1 = std::max(j1, j);
    steps.push_back({i0, j0, i1, j1, sums.box(i0, j0, i1, j1), static_cast<int>(k + 1)});
    if (i0 == 0 && j0 == 0 && i1 == n - 1 && j1 == n - 1)
      break;
  }
  return steps;
}

}  // namespace detail

BoxApproxResult boxApprox(const KdeGrid& grid, double mass_target) {
  requireAlpha(mass_target);
  // Algorithm 1 literally: take the densest remaining cell, grow the box to hold it, stop when
  // the box's mass reaches the target. Cells already inside the box change nothing, so walking
  // the distinct boxes is the same loop.
  const std::vector<detail::BoxStep> steps = detail::boxSequence(grid);
  for (const auto& s : steps) {
    if (s.mass >= mass_target)
      return {s.i0, s.j0, s.i1, s.j1, s.mass, s.iterations};
  }
  const auto& s = steps.back();
  return {s.i0, s.j0, s.i1, s.j1, s.mass, s.iterations};
}

BoxApproxResult minimumAreaBox(const KdeGrid& grid, double mass_target) {
  requireAlpha(mass_target);
  const int n = grid.size();
  BoxApproxResult best{0, 0, n - 1, n - 1, 1.0, 0};
  long best_cells = static_cast<long>(n) * n + 1;
  std::vector<double> col(static_cast<std::size_t>(n));
  for (int i0 = 0; i0 < n; ++i0) {
    std::fill(col.begin(), col.end(), 0.0);
    for (int i1 = i0; i1 < n; ++i1) {
      const long rows = i1 - i0 + 1;
      if (rows >= best_cells)
        break;  // even one column would be larger than the best
      for (int j = 0; j < n; ++j)
        col[j] += grid.weight(i1, j);
      // Shortest column window with mass >= target (all column masses >= 0: two pointers).
      double sum = 0.0;
      int j0 = 0;
      for (int j1 = 0; j1 < n; ++j1) {
        sum += col[j1];
        while (j0 < j1 && sum - col[j0] >= mass_target)
          sum -= col[j0++];
        if (sum >= mass_target) {
          const long cells = rows * (j1 - j0 + 1);
          if (cells < best_cells) {
            best_cells = cells;
            best = {i0, j0, i1, j1, sum, 0};
          }
        }
      }
    }
  }
  return best;
}

}  // namespace obspace
