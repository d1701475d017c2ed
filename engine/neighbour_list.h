#pragma once
// NeighbourList: the element pairs that may touch before the next rebuild (centres
// closer than ri + rj + skin), with each pair's contact history (the elastic shear
// force) and energy tallies. Built with a cell grid in O(N); rebuilt only when some
// element has moved more than skin/2 since the last build; pairs that persist across a
// rebuild keep their history (merge of two lists sorted by (i, j)). Owned by the World;
// the engine thread only.
#include <cstdint>
#include <vector>

namespace decm {

struct NeighbourList {
  // hot: walked every step
  std::vector<std::int32_t> i, j;  // i < j
  std::vector<double> shear;       // elastic shear force of the contact [N]
  // Each pair writes its force on i into slot slot_i[p] and on j into slot_j[p] of the
  // per-element incidence ranges below, so an element sums a contiguous run of slots
  // (in pair order: the same sum whatever the thread count) instead of gathering.
  std::vector<std::int32_t> slot_i, slot_j;
  std::vector<double> sfx, sfy, st;  // force [N] and torque [N m] on the slot's element
  // tallies, folded into totals at rebuilds and when metrics are taken [J]
  std::vector<double> friction_J, damping_J;
  // incidence (CSR): for element e, entries inc[start[e] .. start[e+1]) are
  // 2*pair + (e == j), in pair order, so that the sum order is fixed
  std::vector<std::int32_t> inc_start, inc;
  // positions at the last build [m]
  std::vector<double> x_ref, y_ref;
  double skin = 0;  // [m]
  std::int64_t builds = 0;

  std::size_t size() const { return i.size(); }
  double fx(std::size_t p) const { return sfx[static_cast<std::size_t>(slot_i[p])]; }  // force on i [N]
  double fy(std::size_t p) const { return sfy[static_cast<std::size_t>(slot_i[p])]; }

  // Rebuilds from positions; keeps history of surviving pairs. The tallies of vanished
  // pairs are added to *friction_J / *damping_J, and the elastic energy of a vanished
  // pair's shear spring (ks given) counts as friction.
  void build(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& r, double skin_m,
             double ks, double* friction_J_total, double* damping_J_total);
};

}  // namespace decm
