#include "engine/packing.h"

#include <algorithm>
#include <cmath>

#include "engine/preset.h"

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
      out.x.push_back(xx);
      out.y.push_back(y - (R - r));  // rest on the row below (or the base)
      out.r.push_back(r);
      out.layer.push_back(row);
    }
  }
  out.height_m = 2.0 * R + (max_rows - 1) * row_dy;
  return out;
}

}  // namespace decm
