#include "engine/neighbour_list.h"

#include <algorithm>
#include <cmath>
#include <span>

#include "engine/parallel/scheduler.h"

namespace decm {

void NeighbourList::build(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& r,
                          double skin_m, double ks, double* friction_total, double* damping_total, Scheduler& sched) {
  const std::size_t n = x.size(), old_np = i.size();
  skin = skin_m;
  ++builds;
  double rmax = 0;
  for (double v : r) rmax = std::max(rmax, v);
  grid.x = std::span<const double>(x);
  grid.y = std::span<const double>(y);
  grid.cell = std::max(2.0 * rmax + skin_m, 1e-9);
  const double ks_inv = ks > 0 ? 1.0 / ks : 0.0;
  inc_start.resize(n + 1);
  inc_start[0] = 0;
  own.resize(n);
  x_ref.resize(n);
  y_ref.resize(n);
  // Each OpenMP thread takes a contiguous block of elements: it searches their pairs
  // (a, b > a), counts their incidences, and after the prefix sums merges them with the
  // old list's pairs of the same elements and numbers their slots; the blocks are joined
  // in order. So the list is the one for_each_close_pair gives and the serial merge would
  // keep, for any thread count: a pair's history can only come from the old pair with the
  // same i, which falls in the same block. An element's incidences are numbered in pair
  // order by starting each block's count at the element's incidences in the blocks before
  // it. At 33 x Table 1's dt the list is rebuilt every ~13 steps.
  sched.run([&](int thread, int team_size) {
    const auto nt = static_cast<std::size_t>(team_size), me = static_cast<std::size_t>(thread);
    if (me == 0) blocks.resize(nt);
    sched.barrier();
    Block& b = blocks[me];
    const std::size_t lo = n * me / nt, hi = n * (me + 1) / nt;
    bin_block(x, y, me, nt, lo, hi, sched);
    search_block(r, skin_m, b, lo, hi);
    sched.barrier();
    for (std::size_t e = lo; e < hi; ++e) {
      std::int32_t before = 0;
      for (std::size_t t = 0; t < nt; ++t) {
        const std::int32_t here = blocks[t].fill[e];
        blocks[t].fill[e] = before;
        before += here;
      }
      inc_start[e + 1] = before;
    }
    sched.barrier();
    if (me == 0) {
      size_arrays(n);
    }
    sched.barrier();
    merge_block(b, me, nt, lo, hi, old_np);
    // the positions of this build, each thread its own block's (thread 0 copying them all
    // after the region read half of them from the other core)
    std::copy(x.begin() + static_cast<std::ptrdiff_t>(lo), x.begin() + static_cast<std::ptrdiff_t>(hi),
              x_ref.begin() + static_cast<std::ptrdiff_t>(lo));
    std::copy(y.begin() + static_cast<std::ptrdiff_t>(lo), y.begin() + static_cast<std::ptrdiff_t>(hi),
              y_ref.begin() + static_cast<std::ptrdiff_t>(lo));
    // The pair kernel writes each pair's two slots at every force evaluation, and one
    // follows every rebuild before the slots are read (the first build's are +0 as
    // resized): only the slots past an element's pairs, which must hold +0, are cleared.
    for (std::size_t e = lo; e < hi; ++e)
      for (auto q = static_cast<std::size_t>(inc_start[e + 1] - inc_start[e]); q < static_cast<std::size_t>(slot_cols);
           ++q)
        sfx[q * n + e] = sfy[q * n + e] = st[q * n + e] = 0.0;
  });
  // the tallies of the pairs that are gone, and any stored shear energy, summed in the
  // old list's order as a serial merge adds them: the same bits for any thread count
  for (const Block& c : blocks)
    for (const std::int32_t g : c.gone) {
      const auto q = static_cast<std::size_t>(g);
      if (friction_total) *friction_total += friction_J[q] + 0.5 * shear[q] * shear[q] * ks_inv;
      if (damping_total) *damping_total += damping_J[q];
    }
  i.swap(next_i);
  j.swap(next_j);
  shear.swap(next_shear);
  friction_J.swap(next_friction_J);
  damping_J.swap(next_damping_J);
  index_reach();
}

void NeighbourList::index_reach() {
  const auto np = static_cast<std::int64_t>(j.size());
  const std::int64_t nblocks = (np + kReachBlock - 1) / kReachBlock;
  block_reach.assign(static_cast<std::size_t>(nblocks) + 1, 0);
  std::int32_t top = 0;
  for (std::int64_t b = 0; b < nblocks; ++b) {
    for (std::int64_t p = b * kReachBlock; p < std::min(np, (b + 1) * kReachBlock); ++p)
      top = std::max(top, j[static_cast<std::size_t>(p)] + 1);
    block_reach[static_cast<std::size_t>(b) + 1] = top;
  }
}

// The cell grid: CellGrid::build's counting sort, each thread binning its own block,
// so that the grid lines a thread searches are the ones it wrote (one thread building
// the grid for both made the other's search twice as slow per element with the cores
// 220 ns apart). Within a cell the blocks' elements follow in block order, each block's
// in index order: the order the serial sort gives. On the team, by every thread.
void NeighbourList::bin_block(const std::vector<double>& x, const std::vector<double>& y, std::size_t me,
                              std::size_t nt, std::size_t lo, std::size_t hi, Scheduler& sched) {
  const std::size_t n = x.size();
  Block& b = blocks[me];
  if (lo < hi) b.box = {x[lo], x[lo], y[lo], y[lo]};
  for (std::size_t k = lo; k < hi; ++k) {
    b.box[0] = std::min(b.box[0], x[k]);
    b.box[1] = std::max(b.box[1], x[k]);
    b.box[2] = std::min(b.box[2], y[k]);
    b.box[3] = std::max(b.box[3], y[k]);
  }
  sched.barrier();
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  for (std::size_t t = 0, seen = 0; t < nt; ++t) {
    if (n * t / nt == n * (t + 1) / nt) continue;  // an empty block
    const std::array<double, 4>& c = blocks[t].box;
    xmin = seen ? std::min(xmin, c[0]) : c[0];
    xmax = seen ? std::max(xmax, c[1]) : c[1];
    ymin = seen ? std::min(ymin, c[2]) : c[2];
    ymax = seen++ ? std::max(ymax, c[3]) : c[3];
  }
  if (me == 0) {
    grid.size_for(xmin, xmax, ymin, ymax);
    grid.start.resize(static_cast<std::size_t>(grid.nx * grid.ny) + 1);
  }
  sched.barrier();
  const auto cells = static_cast<std::size_t>(grid.nx * grid.ny);
  b.cell_count.assign(cells, 0);
  for (std::size_t k = lo; k < hi; ++k) ++b.cell_count[grid.bin(k)];
  sched.barrier();
  if (me == 0) {
    // each cell's start, and each block's first place in it (its count becomes that)
    std::int32_t at = 0;
    for (std::size_t c = 0; c < cells; ++c) {
      grid.start[c] = at;
      for (std::size_t t = 0; t < nt; ++t) {
        const std::int32_t here = blocks[t].cell_count[c];
        blocks[t].cell_count[c] = at;
        at += here;
      }
    }
    grid.start[cells] = at;
  }
  sched.barrier();
  for (std::size_t k = lo; k < hi; ++k)
    grid.order[static_cast<std::size_t>(b.cell_count[grid.cell_of(k)]++)] = static_cast<std::int32_t>(k);
  sched.barrier();
}

// The pairs (a, b > a) of the block's elements, and how many incidences each element has
// in the block.
void NeighbourList::search_block(const std::vector<double>& r, double skin_m, Block& b, std::size_t lo,
                                 std::size_t hi) {
  const std::size_t n = r.size();
  const auto reach = [&](std::size_t a, std::size_t c) { return r[a] + r[c] + skin_m; };
  b.j.clear();
  b.fill.assign(n, 0);
  for (std::size_t a = lo; a < hi; ++a) {
    grid.close_to(a, reach, b.near);
    own[a] = static_cast<std::int32_t>(b.near.size());
    b.fill[a] += own[a];
    for (const auto& m : b.near) {
      b.j.push_back(m.j);
      ++b.fill[static_cast<std::size_t>(m.j)];
    }
  }
}

// The new list's arrays, sized for the blocks' pairs, and the incidence starts summed.
// Thread 0 alone, between barriers.
void NeighbourList::size_arrays(std::size_t n) {
  std::size_t np = 0;
  for (Block& c : blocks) {
    c.first = np;
    np += c.j.size();
  }
  // Sized exactly: resize alone doubles a capacity it outgrows (the slot columns kept
  // room for 12 pairs per element where 7 were needed: 120 B per element).
  const auto fit = [](auto& v, std::size_t size) {
    v.reserve(size);
    v.resize(size);
  };
  for (auto* v : {&next_i, &next_j, &slot_i, &slot_j}) fit(*v, np);
  for (auto* v : {&next_shear, &next_friction_J, &next_damping_J}) fit(*v, np);
  fit(inc, 2 * np);
  slot_cols = 0;
  for (std::size_t e = 0; e < n; ++e) {
    slot_cols = std::max(slot_cols, inc_start[e + 1]);
    inc_start[e + 1] += inc_start[e];
  }
  for (auto* v : {&sfx, &sfy, &st}) fit(*v, static_cast<std::size_t>(slot_cols) * n);
}

// The block's new pairs merged with the old list's pairs of its elements (their
// history), and their slots and incidences numbered. On the team, by every thread.
void NeighbourList::merge_block(Block& b, std::size_t me, std::size_t nt, std::size_t lo, std::size_t hi,
                                std::size_t old_np) {
  const auto rows = static_cast<std::int32_t>(x_ref.size());
  // (i, j) as one number, in the list's order
  const auto key = [](std::int32_t a, std::int32_t c) {
    return static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32 | static_cast<std::uint32_t>(c);
  };
  const auto first_old = [&](std::size_t e) {
    return static_cast<std::size_t>(std::lower_bound(i.begin(), i.end(), static_cast<std::int32_t>(e)) - i.begin());
  };
  const std::size_t o_end = me + 1 == nt ? old_np : first_old(hi);
  const std::int32_t *oi = i.data(), *oj = j.data(), *bj = b.j.data(), *from = inc_start.data();
  const double *os = shear.data(), *of = friction_J.data(), *od = damping_J.data();
  std::int32_t *ni = next_i.data(), *nj = next_j.data(), *si = slot_i.data(), *sj = slot_j.data(), *in = inc.data(),
               *fill = b.fill.data();
  double *ns = next_shear.data(), *nf = next_friction_J.data(), *nd = next_damping_J.data();
  const auto same = [&](std::size_t o, std::uint64_t k) { return o < o_end && key(oi[o], oj[o]) == k; };
  // The history comes from the old pairs of elements lo..hi, sorted by (i, j) as the
  // block's new pairs are. Most pairs persist, at a fixed distance between their places
  // in the two lists: that distance, not the place reached, is carried from pair to
  // pair, so that the common case (the same pair at the same distance) does not wait
  // for the previous comparison.
  std::size_t shift = first_old(lo);  // old place - place in the block (mod 2^64)
  b.gone.clear();
  for (std::size_t a = lo, k = 0; a < hi; ++a)
    for (const std::size_t k_end = k + static_cast<std::size_t>(own[a]); k < k_end; ++k) {
      const std::size_t p = b.first + k;
      const std::uint64_t kn = key(static_cast<std::int32_t>(a), bj[k]);
      std::size_t o = k + shift;
      bool kept = same(o, kn);
      if (!kept) {
        while (o < o_end && key(oi[o], oj[o]) < kn) b.gone.push_back(static_cast<std::int32_t>(o++));
        kept = same(o, kn);
        shift = o - k - (kept ? 0 : 1);
      }
      ni[p] = static_cast<std::int32_t>(a);
      nj[p] = bj[k];
      ns[p] = kept ? os[o] : 0.0;
      nf[p] = kept ? of[o] : 0.0;
      nd[p] = kept ? od[o] : 0.0;
    }
  for (std::size_t o = b.j.size() + shift; o < o_end; ++o) b.gone.push_back(static_cast<std::int32_t>(o));
  // The slots, numbered as a serial loop over the pairs would: a's pairs (a, c) come
  // after all its pairs (i, a), i < a, so its slots as i are the ones after its slots
  // as j, in a row. (A pass of its own: merged into the one above, with twelve streams
  // of loads and stores at once, the rebuild took 20 % longer.)
  for (std::size_t a = lo, k = 0; a < hi; ++a) {
    const std::int32_t qa = fill[a];
    for (std::int32_t q = 0; q < own[a]; ++q, ++k) {
      const std::size_t p = b.first + k;
      const auto c = static_cast<std::size_t>(bj[k]);
      in[from[a] + qa + q] = static_cast<std::int32_t>(2 * p);
      in[from[c] + fill[c]] = static_cast<std::int32_t>(2 * p + 1);
      si[p] = (qa + q) * rows + static_cast<std::int32_t>(a);
      sj[p] = fill[c]++ * rows + bj[k];
    }
  }
}

std::size_t NeighbourList::scratch_bytes() const {
  std::size_t bytes = (grid.start.capacity() + grid.order.capacity() + grid.fill.capacity() + grid.cell_x.capacity() +
                       grid.cell_y.capacity()) *
                      sizeof(std::int32_t);
  for (const Block& c : blocks)
    bytes += (c.j.capacity() + c.gone.capacity() + c.fill.capacity()) * sizeof(std::int32_t) +
             c.near.capacity() * sizeof(c.near[0]);
  return bytes + (own.capacity() + next_i.capacity() + next_j.capacity()) * sizeof(std::int32_t) +
         (next_shear.capacity() + next_friction_J.capacity() + next_damping_J.capacity()) * sizeof(double);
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
  index_reach();
}

}  // namespace decm
