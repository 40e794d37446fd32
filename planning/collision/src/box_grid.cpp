#include <obspace/collision/detail/box_grid.hpp>

namespace obspace::collision::detail {
namespace {

// The nearest float at or below / at or above x (infinite beyond float's range).
float down(double x) {
  if (!(x < std::numeric_limits<float>::max()))
    return x >= std::numeric_limits<float>::max() ? std::numeric_limits<float>::max() : x;
  if (x <= -std::numeric_limits<float>::max())
    return -std::numeric_limits<float>::infinity();
  const auto f = static_cast<float>(x);
  return f > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}

float up(double x) {
  return -down(-x);
}

}  // namespace

BoxGrid::BoxGrid(const std::vector<Item>& items) : size_(items.size()) {
  if (items.empty())
    return;
  std::vector<Entry> rounded;
  rounded.reserve(items.size());
  for (const Item& it : items) {
    rounded.push_back({down(it.box.x0), down(it.box.y0), up(it.box.x1), up(it.box.y1), down(it.t0),
                       up(it.t1), it.id});
  }
  Box all{rounded[0].x0, rounded[0].y0, rounded[0].x1, rounded[0].y1};
  std::vector<double> sizes;
  for (const Entry& e : rounded) {
    all.x0 = std::min<double>(all.x0, e.x0), all.y0 = std::min<double>(all.y0, e.y0);
    all.x1 = std::max<double>(all.x1, e.x1), all.y1 = std::max<double>(all.y1, e.y1);
    sizes.push_back(std::max<double>(e.x1 - e.x0, e.y1 - e.y0));
  }
  std::nth_element(sizes.begin(), sizes.begin() + sizes.size() / 2, sizes.end());
  const double w = all.x1 - all.x0, h = all.y1 - all.y0;
  const double n = static_cast<double>(items.size());
  // About one item per cell, no smaller than the median item, at most 4n cells a side.
  cell_ = std::max({sizes[sizes.size() / 2], std::sqrt(w * h / n), std::max(w, h) / (4.0 * n),
                    1e-9 * std::max({1.0, w, h})});
  x0_ = all.x0, y0_ = all.y0;
  columns_ = static_cast<int>(std::min(4.0 * n, std::floor(w / cell_) + 1.0));
  rows_ = static_cast<int>(std::min(4.0 * n, std::floor(h / cell_) + 1.0));
  std::vector<std::uint32_t> count(static_cast<std::size_t>(columns_) * rows_ + 1, 0);
  auto each = [&](const Entry& e, auto&& f) {
    for (int j = row(e.y0); j <= row(e.y1); ++j)
      for (int i = column(e.x0); i <= column(e.x1); ++i)
        f(static_cast<std::size_t>(j) * columns_ + i);
  };
  for (const Entry& e : rounded)
    each(e, [&](std::size_t c) { ++count[c + 1]; });
  for (std::size_t c = 1; c < count.size(); ++c)
    count[c] += count[c - 1];
  cell_start_ = count;
  entries_.resize(count.back());
  for (const Entry& e : rounded)
    each(e, [&](std::size_t c) { entries_[count[c]++] = e; });
}

}  // namespace obspace::collision::detail
