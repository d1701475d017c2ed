#include "engine/neighbour_list.h"

#include <algorithm>
#include <cmath>

namespace decm {

void NeighbourList::build(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& r,
                          double skin_m, double ks, double* friction_total, double* damping_total) {
  const std::size_t n = x.size();
  skin = skin_m;
  ++builds;
  double rmax = 0, xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  if (n > 0) {
    xmin = xmax = x[0];
    ymin = ymax = y[0];
  }
  for (std::size_t k = 0; k < n; ++k) {
    rmax = std::max(rmax, r[k]);
    xmin = std::min(xmin, x[k]);
    xmax = std::max(xmax, x[k]);
    ymin = std::min(ymin, y[k]);
    ymax = std::max(ymax, y[k]);
  }
  const double cell = std::max(1e-9, 2.0 * rmax + skin_m);
  const auto nx = static_cast<std::int64_t>((xmax - xmin) / cell) + 1;
  const auto ny = static_cast<std::int64_t>((ymax - ymin) / cell) + 1;
  std::vector<std::int32_t> start(static_cast<std::size_t>(nx * ny) + 1, 0), order(n);
  std::vector<std::int64_t> cell_of(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto cx = std::clamp<std::int64_t>(static_cast<std::int64_t>((x[k] - xmin) / cell), 0, nx - 1);
    const auto cy = std::clamp<std::int64_t>(static_cast<std::int64_t>((y[k] - ymin) / cell), 0, ny - 1);
    cell_of[k] = cy * nx + cx;
    ++start[static_cast<std::size_t>(cell_of[k]) + 1];
  }
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  {
    std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < n; ++k)
      order[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[k])]++)] = static_cast<std::int32_t>(k);
  }

  std::vector<std::int32_t> ni, nj;
  ni.reserve(i.size() + n / 8);
  nj.reserve(i.size() + n / 8);
  std::vector<std::int32_t> mine;
  for (std::size_t a = 0; a < n; ++a) {
    const std::int64_t cx = cell_of[a] % nx, cy = cell_of[a] / nx;
    mine.clear();
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      const std::int64_t oy = cy + dy;
      if (oy < 0 || oy >= ny) continue;
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const std::int64_t ox = cx + dx;
        if (ox < 0 || ox >= nx) continue;
        const auto c = static_cast<std::size_t>(oy * nx + ox);
        for (auto s = start[c]; s < start[c + 1]; ++s) {
          const auto b = static_cast<std::size_t>(order[static_cast<std::size_t>(s)]);
          if (b <= a) continue;
          const double ddx = x[b] - x[a], ddy = y[b] - y[a];
          const double reach = r[a] + r[b] + skin_m;
          if (ddx * ddx + ddy * ddy < reach * reach) mine.push_back(static_cast<std::int32_t>(b));
        }
      }
    }
    std::sort(mine.begin(), mine.end());
    for (auto b : mine) {
      ni.push_back(static_cast<std::int32_t>(a));
      nj.push_back(b);
    }
  }

  // carry the history over: both lists are sorted by (i, j)
  const std::size_t np = ni.size();
  std::vector<double> nshear(np, 0.0), nfric(np, 0.0), ndamp(np, 0.0);
  const double ks_inv = ks > 0 ? 1.0 / ks : 0.0;
  std::size_t o = 0;
  for (std::size_t p = 0; p < np; ++p) {
    while (o < i.size() && (i[o] < ni[p] || (i[o] == ni[p] && j[o] < nj[p]))) {
      // a pair that is gone: its tallies and any stored shear energy
      if (friction_total) *friction_total += friction_J[o] + 0.5 * shear[o] * shear[o] * ks_inv;
      if (damping_total) *damping_total += damping_J[o];
      ++o;
    }
    if (o < i.size() && i[o] == ni[p] && j[o] == nj[p]) {
      nshear[p] = shear[o];
      nfric[p] = friction_J[o];
      ndamp[p] = damping_J[o];
      ++o;
    }
  }
  for (; o < i.size(); ++o) {
    if (friction_total) *friction_total += friction_J[o] + 0.5 * shear[o] * shear[o] * ks_inv;
    if (damping_total) *damping_total += damping_J[o];
  }
  i = std::move(ni);
  j = std::move(nj);
  shear = std::move(nshear);
  friction_J = std::move(nfric);
  damping_J = std::move(ndamp);

  inc_start.assign(n + 1, 0);
  for (std::size_t p = 0; p < np; ++p) {
    ++inc_start[static_cast<std::size_t>(i[p]) + 1];
    ++inc_start[static_cast<std::size_t>(j[p]) + 1];
  }
  for (std::size_t e = 1; e <= n; ++e) inc_start[e] += inc_start[e - 1];
  inc.assign(2 * np, 0);
  slot_i.resize(np);
  slot_j.resize(np);
  std::vector<std::int32_t> fill(inc_start.begin(), inc_start.end() - 1);
  for (std::size_t p = 0; p < np; ++p) {
    slot_i[p] = fill[static_cast<std::size_t>(i[p])]++;
    slot_j[p] = fill[static_cast<std::size_t>(j[p])]++;
    inc[static_cast<std::size_t>(slot_i[p])] = static_cast<std::int32_t>(2 * p);
    inc[static_cast<std::size_t>(slot_j[p])] = static_cast<std::int32_t>(2 * p + 1);
  }
  sfx.assign(2 * np, 0.0);
  sfy.assign(2 * np, 0.0);
  st.assign(2 * np, 0.0);
  x_ref = x;
  y_ref = y;
}

}  // namespace decm
