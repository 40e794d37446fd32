#pragma once
/// \file
/// Internal (included by collision.hpp and tubes.hpp for their members, and by the flights of
/// obstacle_space's experiments; not an API to build on).
///
/// A static uniform grid over axis-aligned planar boxes, each with a time span: the broad phase of
/// ObstacleField (its parts, over all time) and of TubeSet (its static tubes, and the moving tubes
/// of each time bucket), and a flight's index of its standing obstacles (points: zero-size boxes).
///
/// Built once over a set of items. Cells are about one item each and no smaller than the median
/// item, at most 4n a side. Each cell's list holds a copy of its items' boxes and time spans in
/// single precision, rounded outwards (so the copy holds the item: a conservative test), next to
/// the item's id: a query reads one contiguous list per cell and touches the caller's arrays only
/// for the items that pass. A query visits the cells its box covers and reports each item once,
/// in the cell that holds the lower-left corner of the overlap of the item's box and the query's
/// (clamped to the grid). The items reported are those whose boxes and time spans meet the query's
/// (touching counts) plus, rarely, one within single-precision rounding of it; the caller's exact
/// test decides, so an answer is that of a scan over every item.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <obspace/collision/planning_namespace.hpp>

namespace obspace::collision::detail {

struct Box {
  double x0, y0, x1, y1;
  bool meets(const Box& q) const { return x0 <= q.x1 && x1 >= q.x0 && y0 <= q.y1 && y1 >= q.y0; }
};

class BoxGrid {
 public:
  /// An item: its box, its time span [t0, t1] (infinite ends allowed) and the caller's id.
  struct Item {
    Box box;
    double t0 = -std::numeric_limits<double>::infinity();
    double t1 = std::numeric_limits<double>::infinity();
    std::uint32_t id = 0;
  };

  BoxGrid() = default;
  explicit BoxGrid(const std::vector<Item>& items);

  /// Calls visit(id) for each item whose box meets query and whose time span meets [ta, tb] (up
  /// to single-precision rounding outwards), each once, until it returns true (then true).
  template <class Visit>
  bool any(const Box& query, double ta, double tb, Visit&& visit) const {
    if (size_ == 0)
      return false;
    const int i0 = column(query.x0), i1 = column(query.x1), j0 = row(query.y0), j1 = row(query.y1);
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const std::size_t c = static_cast<std::size_t>(j) * columns_ + i;
        for (std::uint32_t n = cell_start_[c]; n < cell_start_[c + 1]; ++n) {
          const Entry& e = entries_[n];
          if (e.x0 > query.x1 || e.x1 < query.x0 || e.y0 > query.y1 || e.y1 < query.y0 ||
              e.t0 > tb || e.t1 < ta)
            continue;
          if (std::max(column(e.x0), i0) != i || std::max(row(e.y0), j0) != j)
            continue;  // reported in another cell
          if (visit(e.id))
            return true;
        }
      }
    }
    return false;
  }
  /// The same over all time.
  template <class Visit>
  bool any(const Box& query, Visit&& visit) const {
    return any(query, 0.0, 0.0, visit);
  }

  /// The least distance(id) over the items (infinity without items), where distance(id) is at
  /// least the distance from (x, y) to the item's box: rings of cells about the point's cell,
  /// until the next ring lies farther than the best found (an item first met in ring r lies at
  /// least r - 1 cells away; an item met in several cells is measured again, which changes no
  /// minimum).
  template <class Distance>
  double nearest(double x, double y, Distance&& distance) const {
    double best = std::numeric_limits<double>::infinity();
    if (size_ == 0)
      return best;
    auto unclamped = [this](double v, double origin) {  // the cell of the lattice, unclamped
      return static_cast<long>(std::clamp(std::floor((v - origin) / cell_), -1e9, 1e9));
    };
    const long ci = unclamped(x, x0_), cj = unclamped(y, y0_);
    // The rings that meet the grid: from the nearest cell's to the farthest cell's.
    const long first = std::max({0L, -ci, ci - (columns_ - 1), -cj, cj - (rows_ - 1)});
    const long last = std::max(
        {std::abs(ci), std::abs(ci - (columns_ - 1)), std::abs(cj), std::abs(cj - (rows_ - 1))});
    for (long ring = first; ring <= last; ++ring) {
      if (static_cast<double>(ring - 1) * cell_ >= best)
        break;
      for (long j = std::max(cj - ring, 0L); j <= std::min(cj + ring, rows_ - 1L); ++j) {
        for (long i = std::max(ci - ring, 0L); i <= std::min(ci + ring, columns_ - 1L); ++i) {
          if (std::max(std::abs(i - ci), std::abs(j - cj)) != ring)
            continue;  // an earlier ring
          const std::size_t c = static_cast<std::size_t>(j) * columns_ + i;
          for (std::uint32_t n = cell_start_[c]; n < cell_start_[c + 1]; ++n)
            best = std::min(best, static_cast<double>(distance(entries_[n].id)));
        }
      }
    }
    return best;
  }

  std::size_t size() const { return size_; }
  /// Bytes the grid holds (cell offsets and lists).
  std::size_t memoryBytes() const {
    return cell_start_.capacity() * sizeof(std::uint32_t) + entries_.capacity() * sizeof(Entry);
  }

 private:
  struct Entry {
    float x0, y0, x1, y1, t0, t1;
    std::uint32_t id;
  };
  /// The cell index of floor((v - origin) / cell_) clamped to [0, count - 1] (NaN: 0).
  int index(double v, double origin, int count) const {
    const double k = std::floor((v - origin) / cell_);
    return k > 0.0 ? (k < count - 1.0 ? static_cast<int>(k) : count - 1) : 0;
  }
  int column(double x) const { return index(x, x0_, columns_); }
  int row(double y) const { return index(y, y0_, rows_); }

  std::size_t size_ = 0;
  double x0_ = 0.0, y0_ = 0.0, cell_ = 1.0;
  int columns_ = 0, rows_ = 0;
  // cell (i, j) lists the items whose boxes meet it: entries_[cell_start_[c] ..
  // cell_start_[c + 1]), c = j * columns_ + i.
  std::vector<std::uint32_t> cell_start_;
  std::vector<Entry> entries_;
};

}  // namespace obspace::collision::detail
