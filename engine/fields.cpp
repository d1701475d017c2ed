#include "engine/fields.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/cell_grid.h"
#include "engine/frame.h"

namespace decm {

std::vector<NeighbourPair> find_neighbours(std::span<const float> x, std::span<const float> y, std::span<const float> r,
                                           double factor) {
  const std::size_t n = x.size();
  if (n == 0) return {};
  float rmax = 0;
  for (float v : r) rmax = std::max(rmax, v);
  const CellGrid<float> grid(x, y, factor * 2.0 * rmax);
  const auto reach = [&](std::size_t a, std::size_t b) { return factor * (double(r[a]) + r[b]); };
  // Each OpenMP thread takes a contiguous block of elements and its pairs are joined in
  // block order, so the list is the same (sorted by (i, j)) for any thread count. A
  // run's fault finder calls this at every metrics row (callgrind: 8.5 M instructions at
  // 8,993 elements, a third of the row's cost before it ran on the threads).
  std::vector<std::vector<NeighbourPair>> part;
#pragma omp parallel if (n >= 1024)
  {
    const auto nt = static_cast<std::size_t>(omp_get_num_threads()),
               me = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp single
    part.resize(nt);
    const std::size_t lo = n * me / nt, hi = n * (me + 1) / nt;
    std::vector<CellGrid<float>::Near> mine;
    std::vector<NeighbourPair>& out = part[me];
    out.reserve(4 * (hi - lo));
    for (std::size_t a = lo; a < hi; ++a) {
      grid.close_to(a, reach, mine);
      for (const auto& m : mine)
        out.push_back({static_cast<std::int32_t>(a), m.j, static_cast<float>(std::sqrt(m.d2))});
    }
  }
  if (part.size() == 1) return std::move(part[0]);
  std::size_t total = 0;
  for (const auto& p : part) total += p.size();
  std::vector<NeighbourPair> out;
  out.reserve(total);
  for (const auto& p : part) out.insert(out.end(), p.begin(), p.end());
  return out;
}

std::vector<float> neighbour_shift(std::span<const NeighbourPair> pairs, std::span<const float> x,
                                   std::span<const float> y, std::size_t n) {
  constexpr float none = -std::numeric_limits<float>::infinity();
  std::vector<float> s(n, none);
  for (const auto& p : pairs) {
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    const double dx = double(x[j]) - x[i], dy = double(y[j]) - y[i];
    const auto change = static_cast<float>(std::sqrt(dx * dx + dy * dy) - p.d0);
    s[i] = std::max(s[i], change);
    s[j] = std::max(s[j], change);
  }
  for (auto& v : s)
    if (v == none) v = 0.0f;
  return s;
}

std::vector<float> uplift(std::span<const float> y_then, std::span<const float> y_now) {
  std::vector<float> u(y_now.size());
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = y_now[k] - y_then[k];
  return u;
}

// The terms (a square root each) on the OpenMP threads, their sum on one thread in pair
// order: the same bits for any thread count. The terms' buffer is kept per thread.
template <class T>
static double ans_impl(std::span<const NeighbourPair> pairs, std::span<const T> x, std::span<const T> y) {
  if (pairs.empty()) return 0.0;
  thread_local std::vector<double> terms;
  terms.resize(pairs.size());
  double* t = terms.data();
  const auto np = static_cast<std::int64_t>(pairs.size());
#pragma omp parallel for schedule(static) if (np >= 4096)
  for (std::int64_t q = 0; q < np; ++q) {
    const NeighbourPair& p = pairs[static_cast<std::size_t>(q)];
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    const double dx = double(x[j]) - double(x[i]), dy = double(y[j]) - double(y[i]);
    t[q] = std::abs(std::sqrt(dx * dx + dy * dy) - double(p.d0));
  }
  double sum = 0;
  for (std::int64_t q = 0; q < np; ++q) sum += t[q];
  return sum / double(pairs.size());
}
double average_neighbour_shift(std::span<const NeighbourPair> pairs, std::span<const float> x,
                               std::span<const float> y) {
  return ans_impl<float>(pairs, x, y);
}
double average_neighbour_shift(std::span<const NeighbourPair> pairs, std::span<const double> x,
                               std::span<const double> y) {
  return ans_impl<double>(pairs, x, y);
}

void IntervalTracker::set_interval(double interval_m) {
  if (interval_m != interval_m_) {
    interval_m_ = interval_m;
    refs_.clear();
  }
}

void IntervalTracker::apply(Frame& f) {
  // references every quarter interval: the one used is at most a quarter off
  const double spacing = std::max(1e-9, interval_m_ / 4.0);
  if (refs_.empty() || f.convergence_m < refs_.back().convergence_m ||
      f.convergence_m - refs_.back().convergence_m >= spacing) {
    if (!refs_.empty() && f.convergence_m < refs_.back().convergence_m) refs_.clear();  // reset
    Ref r{f.convergence_m, f.x, f.y, find_neighbours(f.x, f.y, f.r)};
    refs_.push_back(std::move(r));
  }
  const double want = f.convergence_m - interval_m_;
  std::size_t best = 0;
  for (std::size_t k = 1; k < refs_.size(); ++k)
    if (std::abs(refs_[k].convergence_m - want) < std::abs(refs_[best].convergence_m - want)) best = k;
  const Ref& ref = refs_[best];
  f.shift = neighbour_shift(ref.pairs, f.x, f.y, f.size());
  f.uplift = uplift(ref.y, f.y);
  f.interval_m = f.convergence_m - ref.convergence_m;
  // drop references older than needed
  std::size_t keep_from = 0;
  while (keep_from + 1 < refs_.size() && refs_[keep_from + 1].convergence_m <= want) ++keep_from;
  if (keep_from > 0) refs_.erase(refs_.begin(), refs_.begin() + static_cast<std::ptrdiff_t>(keep_from));
}

}  // namespace decm
