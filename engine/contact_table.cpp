// The contact table (contact_table.h): its rebuild and its size, and the contact law a
// config makes.
#include "engine/contact_table.h"

#include <cmath>
#include <numbers>

#include "engine/energy_ledger.h"
#include "engine/particles.h"

namespace decm {

ContactLaw law_for(const Config& c, double mu, double cohesion_N) {
  const double R = c.pack.radius_m;
  const double m = c.pack.density_kg_m2 * std::numbers::pi * R * R;
  const double kn = c.material.kn_N_m, ks = c.material.ks_N_m;
  return {kn, ks,        2.0 * c.material.damping * std::sqrt(kn * m), 2.0 * c.material.damping * std::sqrt(ks * m),
          mu, cohesion_N};
}

void ContactTable::rebuild(const Particles& p, EnergyLedger& e, Scheduler& sched) {
  pairs.build(p.x, p.y, p.r, skin, law.ks, &e.folded_friction_J, &e.folded_damping_J, sched);
  max_disp2_since_build = 0;
}

std::size_t ContactTable::bytes() const {
  std::size_t b = 0;
  const auto add = [&b](const auto& v) { b += v.capacity() * sizeof(v[0]); };
  for (const auto* v : {&pairs.shear, &pairs.sfx, &pairs.sfy, &pairs.st, &pairs.friction_J, &pairs.damping_J,
                        &pairs.x_ref, &pairs.y_ref})
    add(*v);
  for (const auto* v : {&pairs.i, &pairs.j, &pairs.slot_i, &pairs.slot_j, &pairs.inc_start, &pairs.inc}) add(*v);
  add(packed);
  return b + pairs.scratch_bytes();
}

}  // namespace decm
