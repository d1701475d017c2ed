#include "engine/neighbour_list.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <span>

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
  {
    // The pairs within ri + rj + skin, sorted by (i, j). Each OpenMP thread searches a
    // contiguous block of elements and the blocks are joined in order, so the list is the
    // one for_each_close_pair gives, for any thread count. At 33 x Table 1's dt the list
    // is rebuilt every ~13 steps and the search was a fifth of a step, on one thread.
    const CellGrid<double> grid(std::span<const double>(x), std::span<const double>(y), 2.0 * rmax + skin_m);
    const auto reach = [&](std::size_t a, std::size_t b) { return r[a] + r[b] + skin_m; };
    std::vector<std::vector<std::int32_t>> part_i, part_j;
#pragma omp parallel if (n >= 1024)
    {
      const auto nt = static_cast<std::size_t>(omp_get_num_threads()),
                 me = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp single
      {
        part_i.resize(nt);
        part_j.resize(nt);
      }
      const std::size_t lo = n * me / nt, hi = n * (me + 1) / nt;
      std::vector<CellGrid<double>::Near> mine;
      auto& oi = part_i[me];
      auto& oj = part_j[me];
      oi.reserve(4 * (hi - lo));
      oj.reserve(4 * (hi - lo));
      for (std::size_t a = lo; a < hi; ++a) {
        grid.close_to(a, reach, mine);
        for (const auto& m : mine) {
          oi.push_back(static_cast<std::int32_t>(a));
          oj.push_back(m.j);
        }
      }
    }
    std::size_t total = 0;
    for (const auto& p : part_i) total += p.size();
    ni.reserve(total);
    nj.reserve(total);
    for (std::size_t t = 0; t < part_i.size(); ++t) {
      ni.insert(ni.end(), part_i[t].begin(), part_i[t].end());
      nj.insert(nj.end(), part_j[t].begin(), part_j[t].end());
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
