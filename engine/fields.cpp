#include "engine/fields.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/cell_grid.h"
#include "engine/frame.h"

namespace decm {

std::vector<NeighbourPair> find_neighbours(std::span<const float> x, std::span<const float> y, std::span<const float> r,
                                           double factor) {
  std::vector<NeighbourPair> out;
  float rmax = 0;
  for (float v : r) rmax = std::max(rmax, v);
  for_each_close_pair(
      x, y, factor * 2.0 * rmax, [&](std::size_t a, std::size_t b) { return factor * (double(r[a]) + r[b]); },
      [&](std::size_t a, std::size_t b, double d2) {
        out.push_back({static_cast<std::int32_t>(a), static_cast<std::int32_t>(b), static_cast<float>(std::sqrt(d2))});
      });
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

template <class T>
static double ans_impl(std::span<const NeighbourPair> pairs, std::span<const T> x, std::span<const T> y) {
  if (pairs.empty()) return 0.0;
  double sum = 0;
  for (const auto& p : pairs) {
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    const double dx = double(x[j]) - double(x[i]), dy = double(y[j]) - double(y[i]);
    sum += std::abs(std::sqrt(dx * dx + dy * dy) - double(p.d0));
  }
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
