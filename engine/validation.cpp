#include "engine/validation.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iterator>
#include <limits>
#include <numeric>

#include "engine/fields.h"

namespace decm {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

PowerFit fit_power(const std::vector<double>& x, const std::vector<double>& y) {
  PowerFit f{kNaN, kNaN, kNaN, kNaN, 0};
  double sx = 0, sy = 0, sxx = 0, sxy = 0, kn = 0, kd = 0, n = 0, ym = 0;
  for (std::size_t k = 0; k < std::min(x.size(), y.size()); ++k) {
    if (!(x[k] > 0) || !(y[k] > 0)) continue;
    const double lx = std::log(x[k]), ly = std::log(y[k]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly, n += 1;
    kn += y[k] * std::sqrt(x[k]), kd += x[k], ym += y[k];
  }
  f.points = static_cast<int>(n);
  if (n < 3 || n * sxx - sx * sx <= 0) return f;
  f.exponent = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  f.a = std::exp((sy - f.exponent * sx) / n);
  f.K = kn / kd;
  ym /= n;
  double res = 0, tot = 0;
  for (std::size_t k = 0; k < std::min(x.size(), y.size()); ++k) {
    if (!(x[k] > 0) || !(y[k] > 0)) continue;
    const double e = y[k] - f.K * std::sqrt(x[k]);
    res += e * e;
    tot += (y[k] - ym) * (y[k] - ym);
  }
  f.r2_sqrt = tot > 0 ? 1.0 - res / tot : kNaN;
  return f;
}

LayerPairs& LayerPairs::operator+=(const LayerPairs& o) {
  within += o.within, within_broken += o.within_broken, across += o.across, across_broken += o.across_broken;
  return *this;
}

double LayerPairs::ratio() const {
  if (!(across > 0) || !(within > 0) || !(within_broken > 0)) return kNaN;
  return (across_broken / across) / (within_broken / within);
}

LayerPairs layer_pairs(const Frame& then, const Frame& now, double threshold_m) {
  LayerPairs p;
  for (const auto& q : find_neighbours(then.x, then.y, then.r)) {
    const int dl = std::abs(then.layer[q.i] - then.layer[q.j]);
    if (dl > 1) continue;
    const double d = std::hypot(double(now.x[q.i]) - now.x[q.j], double(now.y[q.i]) - now.y[q.j]);
    const bool broken = std::abs(d - q.d0) > threshold_m;
    (dl == 1 ? p.across : p.within) += 1;
    (dl == 1 ? p.across_broken : p.within_broken) += broken;
  }
  return p;
}

double top_share(std::vector<double> v, double fraction) {
  if (v.empty()) return kNaN;
  for (double& s : v) s = std::max(0.0, s);
  std::sort(v.begin(), v.end(), std::greater<>());
  const double total = std::accumulate(v.begin(), v.end(), 0.0);
  if (!(total > 0)) return kNaN;
  const auto top = std::max<std::size_t>(1, static_cast<std::size_t>(fraction * v.size()));
  return std::accumulate(v.begin(), v.begin() + std::min(top, v.size()), 0.0) / total;
}

std::vector<std::size_t> top_indices(const std::vector<double>& v, std::size_t count) {
  std::vector<std::size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  count = std::min(count, v.size());
  std::partial_sort(idx.begin(), idx.begin() + count, idx.end(),
                    [&](std::size_t a, std::size_t b) { return v[a] > v[b] || (v[a] == v[b] && a < b); });
  idx.resize(count);
  std::sort(idx.begin(), idx.end());
  return idx;
}

double overlap(const std::vector<std::size_t>& a, const std::vector<std::size_t>& b) {
  std::vector<std::size_t> both;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
  const double any = double(a.size() + b.size() - both.size());
  return any > 0 ? both.size() / any : kNaN;
}

std::vector<double> uplift_zone_centres(const Frame& then, const Frame& now, double bin_m) {
  std::vector<double> out;
  const auto nb = static_cast<std::size_t>(std::ceil(now.backstop_x_m / bin_m));
  if (nb < 3) return out;
  std::vector<double> u(nb, 0.0), ux(nb, 0.0);
  for (std::size_t i = 0; i < now.size(); ++i) {
    const double up = double(now.y[i]) - then.y[i];
    if (up <= 0) continue;
    const auto b = std::min(nb - 1, static_cast<std::size_t>(std::max(0.0, double(now.x[i])) / bin_m));
    u[b] += up;
    ux[b] += up * now.x[i];
  }
  const double top = *std::max_element(u.begin(), u.end());
  if (!(top > 0)) return out;
  for (std::size_t b = 0; b < nb;) {
    if (u[b] < 0.25 * top) {
      ++b;
      continue;
    }
    const std::size_t b0 = b;
    double su = 0, sux = 0;
    for (; b < nb && u[b] >= 0.25 * top; ++b) su += u[b], sux += ux[b];
    // within a bin of a wall (the last bin is rarely full: the pack ends short of the backstop)
    if (b0 > 1 && b < nb - 1) out.push_back(sux / su);
  }
  return out;
}

}  // namespace decm
