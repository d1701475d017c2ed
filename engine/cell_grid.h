#pragma once
// The pair search shared by the neighbour list (contacts) and the fields (the paper's
// neighbours within 1.5 (ri + rj)): a uniform grid of cells at least as large as the
// largest reach, elements bucketed by a counting sort, each element's 3x3 block of
// cells scanned. O(N) for a pack of bounded density. Pure function; any thread.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

namespace decm {

// The grid: elements bucketed by cell. Built, then queried per element (from any number
// of threads: queries only read it). build() may be called again on new positions. The
// neighbour list keeps one grid and fills these arrays itself at each rebuild, the same
// counting sort split over its threads (neighbour_list.cpp), so that they are allocated
// once, not at every rebuild.
template <class T>
struct CellGrid {
  std::span<const T> x, y;
  double cell = 0;
  double x_min = 0, y_min = 0;  // the grid's corner [m]
  std::int64_t nx = 0, ny = 0;
  std::vector<std::int32_t> start, order, fill;
  std::vector<std::int32_t> cell_x, cell_y;  // each element's cell (kept apart: no division per query)

  CellGrid() = default;
  CellGrid(std::span<const T> xs, std::span<const T> ys, double cell_size) { build(xs, ys, cell_size); }

  void build(std::span<const T> xs, std::span<const T> ys, double cell_size) {
    x = xs;
    y = ys;
    const std::size_t n = x.size();
    if (n == 0) return;
    double xmin = x[0], xmax = x[0], ymin = y[0], ymax = y[0];
    for (std::size_t k = 0; k < n; ++k) {
      xmin = std::min<double>(xmin, x[k]);
      xmax = std::max<double>(xmax, x[k]);
      ymin = std::min<double>(ymin, y[k]);
      ymax = std::max<double>(ymax, y[k]);
    }
    cell = std::max(cell_size, 1e-9);
    size_for(xmin, xmax, ymin, ymax);
    start.assign(static_cast<std::size_t>(nx * ny) + 1, 0);
    for (std::size_t k = 0; k < n; ++k) ++start[bin(k) + 1];
    for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
    fill.assign(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < n; ++k)
      order[static_cast<std::size_t>(fill[cell_of(k)]++)] = static_cast<std::int32_t>(k);
  }

  // The grid's cells for elements within [xmin, xmax] x [ymin, ymax] (cell set), and
  // room for each element's cell: build()'s first part, also for a build split over
  // threads (the neighbour list's).
  void size_for(double xmin, double xmax, double ymin, double ymax) {
    nx = static_cast<std::int64_t>((xmax - xmin) / cell) + 1;
    ny = static_cast<std::int64_t>((ymax - ymin) / cell) + 1;
    x_min = xmin;
    y_min = ymin;
    order.resize(x.size());
    cell_x.resize(x.size());
    cell_y.resize(x.size());
  }
  // Element k's cell, kept in cell_x and cell_y; returns its index (after size_for).
  std::size_t bin(std::size_t k) {
    cell_x[k] = static_cast<std::int32_t>(
        std::clamp<std::int64_t>(static_cast<std::int64_t>((x[k] - x_min) / cell), 0, nx - 1));
    cell_y[k] = static_cast<std::int32_t>(
        std::clamp<std::int64_t>(static_cast<std::int64_t>((y[k] - y_min) / cell), 0, ny - 1));
    return cell_of(k);
  }
  std::size_t cell_of(std::size_t k) const {
    return static_cast<std::size_t>(std::int64_t{cell_y[k]} * nx + std::int64_t{cell_x[k]});
  }

  struct Near {
    std::int32_t j;
    double d2;
  };
  // The elements b > a closer to a than reach(a, b), ordered by b, into `mine` (cleared).
  // A row's three cells are consecutive in `order`: one run of candidates per row.
  template <class Reach>
  void close_to(std::size_t a, Reach&& reach, std::vector<Near>& mine) const {
    const std::int64_t cx = cell_x[a], cy = cell_y[a];
    const std::int64_t x0 = std::max<std::int64_t>(cx - 1, 0), x1 = std::min(cx + 1, nx - 1);
    mine.clear();
    for (std::int64_t oy = std::max<std::int64_t>(cy - 1, 0); oy <= std::min(cy + 1, ny - 1); ++oy) {
      const auto s1 = start[static_cast<std::size_t>(oy * nx + x1) + 1];
      for (auto s = start[static_cast<std::size_t>(oy * nx + x0)]; s < s1; ++s) {
        const auto b = static_cast<std::size_t>(order[static_cast<std::size_t>(s)]);
        if (b <= a) continue;
        const double dx = double(x[b]) - double(x[a]), dy = double(y[b]) - double(y[a]);
        const double d2 = dx * dx + dy * dy, re = reach(a, b);
        if (d2 < re * re) mine.push_back({static_cast<std::int32_t>(b), d2});
      }
    }
    // by insertion: a handful of elements (3 in a close pack), where std::sort's call and
    // set-up cost more than the sort
    for (std::size_t k = 1; k < mine.size(); ++k)
      for (std::size_t m = k; m > 0 && mine[m].j < mine[m - 1].j; --m) std::swap(mine[m], mine[m - 1]);
  }
};

// Calls pair(i, j, d2) for every i < j whose centres are closer than reach(i, j)
// (squared distance d2), ordered by i and then by j. `cell` must be >= every reach.
template <class T, class Reach, class Pair>
void for_each_close_pair(std::span<const T> x, std::span<const T> y, double cell, Reach&& reach, Pair&& pair) {
  const std::size_t n = x.size();
  if (n == 0) return;
  const CellGrid<T> grid(x, y, cell);
  std::vector<typename CellGrid<T>::Near> mine;
  for (std::size_t a = 0; a < n; ++a) {
    grid.close_to(a, reach, mine);
    for (const auto& m : mine) pair(a, static_cast<std::size_t>(m.j), m.d2);
  }
}

}  // namespace decm
