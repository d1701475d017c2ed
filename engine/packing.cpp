#include "engine/packing.h"

#include <algorithm>
#include <cmath>

#include "engine/preset.h"
#include "engine/wall_contact.h"

namespace decm {

Pack make_pack(const Config& c) {
  const PackConfig& p = c.pack;
  Pack out;
  out.rng = Rng(p.seed);
  const double R = p.radius_m;
  const double row_dy = R * std::sqrt(3.0);
  const double lattice_len = 2.0 * R * p.bottom_row;
  out.length_m = p.length_m > 0 ? p.length_m : lattice_len;
  if (out.length_m + 1e-9 < lattice_len)
    throw ConfigError(c.source, 0, "pack.length_m",
                      "the pack (" + std::to_string(lattice_len) + " m for " + std::to_string(p.bottom_row) +
                          " discs) does not fit between the walls (" + std::to_string(out.length_m) + " m)");
  const int max_rows = p.layer_steps.empty() ? p.rows : *std::max_element(p.layer_steps.begin(), p.layer_steps.end());
  const double seg_w = p.layer_steps.empty() ? 0.0 : lattice_len / double(p.layer_steps.size());
  std::vector<std::int64_t> band;  // 2R-wide column of the lattice site (see the end)
  // The backstop's rounded foot (backstop.foot_radius_m) takes the corner of the box: a
  // disc that the arc would overlap is left out (one of the bottom row at 2R).
  const bool foot = c.motion.foot_radius_m > 0 && c.backstop.enabled && c.base.enabled && !c.shear_box.enabled;
  const Foot arc{foot ? c.motion.foot_radius_m : 0.0, out.length_m - c.motion.foot_radius_m};
  const auto overlaps_foot = [&](double xc, double yc, double rc) {
    return arc.holds(xc, yc) && foot_contact(arc, xc, yc, rc).touching;
  };
  for (int row = 0; row < max_rows; ++row) {
    const bool odd = (row % 2) == 1;
    const int count = odd ? p.bottom_row - 1 : p.bottom_row;
    const double y = R + row * row_dy;
    for (int k = 0; k < count; ++k) {
      const double x = (odd ? 2.0 * R : R) + 2.0 * R * k;
      if (!p.layer_steps.empty()) {
        const auto seg = std::min<std::size_t>(static_cast<std::size_t>(x / seg_w), p.layer_steps.size() - 1);
        if (row >= p.layer_steps[seg]) continue;
      }
      double r = R;
      double xx = x;
      // shrink a little and shift within the freed gap: never an initial overlap
      if (p.radius_spread > 0) r *= 1.0 - p.radius_spread * out.rng.uniform();
      if (p.perturbation > 0) {
        r *= 1.0 - p.perturbation * out.rng.uniform();
        xx += (R - r) * (2.0 * out.rng.uniform() - 1.0);
      }
      // (after the draws, so that the other discs are those of the sharp corner)
      if (overlaps_foot(xx, y - (R - r), r)) continue;
      out.x.push_back(xx);
      out.y.push_back(y - (R - r));  // rest on the row below (or the base)
      out.r.push_back(r);
      out.layer.push_back(row);
      band.push_back(odd ? k + 1 : k);
    }
  }
  out.height_m = 2.0 * R + (max_rows - 1) * row_dy;
  // Numbered column by column, bottom to top, rather than row by row. The OpenMP
  // threads take the elements in contiguous halves, and the pairs that join the halves
  // carry forces (and element records) from one core to the other every step: across a
  // vertical cut they are the few pairs of one column of the pack, across a horizontal cut
  // a whole row's. Between this VM's two cores a cache line takes about 240 ns one way, and
  // the column order made two threads 7-15 % faster on Table 1's pack (docs/PERFORMANCE.md).
  // The draws above are made in row order, so the elements are the same either way.
  std::vector<std::size_t> order(out.x.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return band[a] < band[b]; });
  Pack sorted = out;
  for (std::size_t k = 0; k < order.size(); ++k) {
    sorted.x[k] = out.x[order[k]];
    sorted.y[k] = out.y[order[k]];
    sorted.r[k] = out.r[order[k]];
    sorted.layer[k] = out.layer[order[k]];
  }
  return sorted;
}

}  // namespace decm
