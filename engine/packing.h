#pragma once
// Packing: the initial positions of the elements, before settling. Pure function of the
// config (and its seed). Any thread.
#include <cstdint>
#include <vector>

#include "engine/config.h"
#include "engine/rng.h"

namespace decm {

struct Pack {
  std::vector<double> x, y, r;      // centres and radii [m]
  std::vector<std::int32_t> layer;  // row index, 0 at the base
  double length_m = 0;              // between the left wall and the backstop [m]
  double height_m = 0;              // top of the highest row [m]
  Rng rng;                          // state after drawing the pack
};

// Triangular lattice, rows spaced R sqrt 3, rows alternating n and n-1 discs (the paper's
// Fig. 2), optionally stepped (Fig. 17). Throws ConfigError when the pack cannot be made.
Pack make_pack(const Config& c);

}  // namespace decm
