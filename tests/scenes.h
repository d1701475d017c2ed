#pragma once
// Hand-made scenes shared by the tests: a config with nothing in it but what a test
// asks for, and small packs.
#include <cmath>
#include <numbers>

#include "engine/config.h"
#include "engine/packing.h"
#include "engine/testing.h"
#include "engine/world.h"

namespace decm::test {

// Table 1 material, no walls, no gravity, no settling; dt as in Table 1.
inline Config bare_config() {
  Config c;
  c.name = "test";
  c.base.enabled = c.left.enabled = c.backstop.enabled = false;
  c.time.gravity_m_s2 = 0.0;
  c.settle.enabled = false;
  c.motion.speed_m_s = 0.0;
  return c;
}

inline Pack pack_of(std::initializer_list<std::array<double, 3>> xyr) {
  Pack p;
  for (const auto& e : xyr) {
    p.x.push_back(e[0]);
    p.y.push_back(e[1]);
    p.r.push_back(e[2]);
    p.layer.push_back(0);
  }
  return p;
}

inline double element_mass(const Config& c, double r) { return c.pack.density_kg_m2 * std::numbers::pi * r * r; }

// A small wedge: rows x n discs between the walls, settled by the World itself.
inline Config small_wedge(int rows = 4, int n = 40) {
  Config c;
  c.name = "small";
  c.pack.rows = rows;
  c.pack.bottom_row = n;
  c.motion.step_m = 0.018;
  return c;
}

}  // namespace decm::test
