#pragma once
// NeighbourList: the element pairs that may touch before the next rebuild (centres
// closer than ri + rj + skin), with each pair's contact history (the elastic shear
// force) and energy tallies. Built with a cell grid in O(N); rebuilt only when some
// element has moved more than skin/2 since the last build; pairs that persist across a
// rebuild keep their history (merge of two lists sorted by (i, j)). Owned by the World;
// the engine thread only.
#include <array>
#include <cstdint>
#include <vector>

#include "engine/cell_grid.h"

namespace decm {

class Scheduler;

struct NeighbourList {
  // hot: walked every step
  std::vector<std::int32_t> i, j;  // i < j
  std::vector<double> shear;       // elastic shear force of the contact [N]
  // Each pair writes its force on i into slot slot_i[p] and on j into slot_j[p], so an
  // element sums its own slots (in pair order: the same sum whatever the thread count)
  // instead of gathering. The slots are columns (ELLPACK): the q-th pair of element e, in
  // pair order, writes slot q * n + e, for q below slot_cols (the most pairs any element
  // has: 6 in Table 1's pack, where 86 % of the elements have 6). So four neighbouring
  // elements sum their q-th slots with one vector load per column; the slots of an
  // element with fewer pairs hold +0 and add nothing (a sum that starts at +0 is never
  // -0, and x + 0 = x for any other x), so the sum has the bits of a sum over its own
  // pairs alone.
  std::vector<std::int32_t> slot_i, slot_j;
  std::vector<double> sfx, sfy, st;  // force [N] and torque [N m] on the slot's element
  std::int32_t slot_cols = 0;
  // tallies, folded into totals at rebuilds and when metrics are taken [J]
  std::vector<double> friction_J, damping_J;
  // incidence (CSR): for element e, entries inc[start[e] .. start[e+1]) are
  // 2*pair + (e == j), in pair order (the q-th is the pair of e's slot column q)
  std::vector<std::int32_t> inc_start, inc;
  // positions at the last build [m]
  std::vector<double> x_ref, y_ref;
  double skin = 0;  // [m]
  std::int64_t builds = 0;
  // block_reach[b]: one past the largest j of the pairs in blocks [0, b) of kReachBlock pairs
  // (0 for b = 0), so the elements those pairs touch are all below it; b runs to the
  // number of blocks, a last partial one included. Set by build() and slots_from_csr().
  static constexpr std::int64_t kReachBlock = 256;
  std::vector<std::int32_t> block_reach;
  void index_reach();

  std::size_t size() const { return i.size(); }
  double fx(std::size_t p) const { return sfx[static_cast<std::size_t>(slot_i[p])]; }  // force on i [N]
  double fy(std::size_t p) const { return sfy[static_cast<std::size_t>(slot_i[p])]; }

  // Rebuilds from positions; keeps history of surviving pairs. The tallies of vanished
  // pairs are added to *friction_J / *damping_J, and the elastic energy of a vanished
  // pair's shear spring (ks given) counts as friction.
  // The slots as snapshots hold them (format 2, before the columns): numbered along the
  // incidence, element e's q-th slot at inc_start[e] + q. to_csr fills the four arrays
  // from the columns; from_csr sets the columns from them (inc_start already set).
  void slots_to_csr(std::vector<std::int32_t>& si, std::vector<std::int32_t>& sj, std::vector<double>& fx,
                    std::vector<double>& fy, std::vector<double>& t) const;
  void slots_from_csr(const std::vector<std::int32_t>& si, const std::vector<std::int32_t>& sj,
                      const std::vector<double>& fx, const std::vector<double>& fy, const std::vector<double>& t);

  // On the scheduler's team (a parallel phase of its own).
  void build(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& r, double skin_m,
             double ks, double* friction_J_total, double* damping_J_total, Scheduler& sched);

  // bytes held by the scratch arrays below (their capacity), for `decm bench`
  std::size_t scratch_bytes() const;

  // Scratch of build(), kept from one build to the next, so that a rebuild allocates
  // nothing once the list has its size. The new list is assembled in next_* (the old one
  // is read meanwhile) and swapped with the live arrays, which become the next build's
  // scratch. One Block per OpenMP thread, for a contiguous block of elements.
  struct Block {
    std::vector<std::int32_t> j;               // the j of the block's pairs, as searched
    std::vector<CellGrid<double>::Near> near;  // close_to's answer for one element
    std::vector<std::int32_t> gone;            // old pairs of the block's elements that vanished
    std::vector<std::int32_t> fill;            // [element] incidences in earlier blocks, then so far
    std::size_t first = 0;                     // the block's first pair in the new list
    std::array<double, 4> box{};               // its elements' x min, x max, y min, y max [m]
    std::vector<std::int32_t> cell_count;      // [cell] its elements there, then its first place in order
  };
  CellGrid<double> grid;
  std::vector<Block> blocks;
  std::vector<std::int32_t> own;  // [element e] how many new pairs (e, b > e) it has
  std::vector<std::int32_t> next_i, next_j;
  std::vector<double> next_shear, next_friction_J, next_damping_J;

 private:
  // The phases of build(), for block `me` of `nt` (elements lo..hi).
  void bin_block(const std::vector<double>& x, const std::vector<double>& y, std::size_t me, std::size_t nt,
                 std::size_t lo, std::size_t hi, Scheduler& sched);
  void search_block(const std::vector<double>& r, double skin_m, Block& b, std::size_t lo, std::size_t hi);
  void size_arrays(std::size_t n);
  void merge_block(Block& b, std::size_t me, std::size_t nt, std::size_t lo, std::size_t hi, std::size_t old_np);
};

}  // namespace decm
