#include "engine/neighbour_list.h"

#include <algorithm>
#include <cmath>

#include "engine/cell_grid.h"

namespace decm {

void NeighbourList::build(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& r,
                          double skin_m, double ks, double* friction_total, double* damping_total) {
  const std::size_t n = x.size();
  skin = skin_m;
  ++builds;
  double rmax = 0;
  for (double v : r) rmax = std::max(rmax, v);
  std::vector<std::int32_t> ni, nj;
  ni.reserve(i.size() + n / 8);
  nj.reserve(i.size() + n / 8);
  for_each_close_pair(
      std::span<const double>(x), std::span<const double>(y), 2.0 * rmax + skin_m,
      [&](std::size_t a, std::size_t b) { return r[a] + r[b] + skin_m; },
      [&](std::size_t a, std::size_t b, double) {
        ni.push_back(static_cast<std::int32_t>(a));
        nj.push_back(static_cast<std::int32_t>(b));
      });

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
