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
  slot_cols = 0;
  for (std::size_t e = 0; e < n; ++e) slot_cols = std::max(slot_cols, inc_start[e + 1] - inc_start[e]);
  inc.assign(2 * np, 0);
  slot_i.resize(np);
  slot_j.resize(np);
  std::vector<std::int32_t> fill(n, 0);  // pairs of each element so far
  const auto rows = static_cast<std::int32_t>(n);
  for (std::size_t p = 0; p < np; ++p) {
    const auto a = static_cast<std::size_t>(i[p]), b = static_cast<std::size_t>(j[p]);
    inc[static_cast<std::size_t>(inc_start[a] + fill[a])] = static_cast<std::int32_t>(2 * p);
    inc[static_cast<std::size_t>(inc_start[b] + fill[b])] = static_cast<std::int32_t>(2 * p + 1);
    slot_i[p] = fill[a]++ * rows + i[p];
    slot_j[p] = fill[b]++ * rows + j[p];
  }
  sfx.assign(static_cast<std::size_t>(slot_cols) * n, 0.0);
  sfy.assign(sfx.size(), 0.0);
  st.assign(sfx.size(), 0.0);
  x_ref = x;
  y_ref = y;
}

void NeighbourList::slots_to_csr(std::vector<std::int32_t>& si, std::vector<std::int32_t>& sj, std::vector<double>& fx,
                                 std::vector<double>& fy, std::vector<double>& t) const {
  const std::size_t n = inc_start.empty() ? 0 : inc_start.size() - 1;
  // slot q * n + e of the columns is slot inc_start[e] + q along the incidence
  const auto csr = [&](std::int32_t s) {
    const auto u = static_cast<std::size_t>(s);
    return inc_start[u % n] + static_cast<std::int32_t>(u / n);
  };
  si.resize(slot_i.size());
  sj.resize(slot_j.size());
  for (std::size_t p = 0; p < slot_i.size(); ++p) {
    si[p] = csr(slot_i[p]);
    sj[p] = csr(slot_j[p]);
  }
  fx.assign(inc.size(), 0.0);
  fy.assign(inc.size(), 0.0);
  t.assign(inc.size(), 0.0);
  for (std::size_t e = 0; e < n; ++e)
    for (std::int32_t q = 0; q < inc_start[e + 1] - inc_start[e]; ++q) {
      const std::size_t from = static_cast<std::size_t>(q) * n + e, to = static_cast<std::size_t>(inc_start[e] + q);
      fx[to] = sfx[from];
      fy[to] = sfy[from];
      t[to] = st[from];
    }
}

void NeighbourList::slots_from_csr(const std::vector<std::int32_t>& si, const std::vector<std::int32_t>& sj,
                                   const std::vector<double>& fx, const std::vector<double>& fy,
                                   const std::vector<double>& t) {
  const std::size_t n = inc_start.empty() ? 0 : inc_start.size() - 1;
  slot_cols = 0;
  for (std::size_t e = 0; e < n; ++e) slot_cols = std::max(slot_cols, inc_start[e + 1] - inc_start[e]);
  // element of a slot along the incidence: the pair's i or j, and its place in that run
  const auto column = [&](std::int32_t s, std::int32_t e) {
    return (s - inc_start[static_cast<std::size_t>(e)]) * static_cast<std::int32_t>(n) + e;
  };
  slot_i.resize(si.size());
  slot_j.resize(sj.size());
  for (std::size_t p = 0; p < si.size(); ++p) {
    slot_i[p] = column(si[p], i[p]);
    slot_j[p] = column(sj[p], j[p]);
  }
  sfx.assign(static_cast<std::size_t>(slot_cols) * n, 0.0);
  sfy.assign(sfx.size(), 0.0);
  st.assign(sfx.size(), 0.0);
  for (std::size_t e = 0; e < n; ++e)
    for (std::int32_t q = 0; q < inc_start[e + 1] - inc_start[e]; ++q) {
      const std::size_t to = static_cast<std::size_t>(q) * n + e, from = static_cast<std::size_t>(inc_start[e] + q);
      sfx[to] = fx[from];
      sfy[to] = fy[from];
      st[to] = t[from];
    }
}

}  // namespace decm
