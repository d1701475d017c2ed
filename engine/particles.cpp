// The elements' arrays (particles.h) and the energy ledger's (energy_ledger.h): their
// making and their size.
#include "engine/particles.h"

#include <algorithm>
#include <numbers>

#include "engine/config.h"
#include "engine/energy_ledger.h"
#include "engine/packing.h"

namespace decm {

namespace {
template <class... V>
std::size_t capacity_bytes(const V&... v) {
  return ((v.capacity() * sizeof(v[0])) + ... + 0);
}
}  // namespace

void Particles::init(const Config& c, Pack& pk) {
  n = pk.x.size();
  x = std::move(pk.x);
  y = std::move(pk.y);
  r = std::move(pk.r);
  for (auto* v : {&th, &vx, &vy, &w, &dx, &dy, &dth, &fx, &fy, &tq}) v->assign(n, 0.0);
  mass.resize(n);
  inv_m.resize(n);
  inv_i.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    mass[k] = c.pack.density_kg_m2 * std::numbers::pi * r[k] * r[k];
    inv_m[k] = 1.0 / mass[k];
    inv_i[k] = 1.0 / (0.5 * mass[k] * r[k] * r[k]);
  }
}

std::size_t Particles::bytes() const {
  return capacity_bytes(x, y, th, vx, vy, w, dx, dy, dth, fx, fy, tq, r, inv_m, inv_i, mass);
}

std::size_t ParticleOrigins::bytes() const { return capacity_bytes(x0, y0, layer); }

void EnergyLedger::init(std::size_t n, std::size_t walls) {
  work_J.assign(n, 0.0);
  damping_J.assign(n, 0.0);
  wall_friction_J.assign(walls * n, 0.0);
}

void EnergyLedger::clear() {
  folded_friction_J = folded_damping_J = 0;
  std::fill(work_J.begin(), work_J.end(), 0.0);
  std::fill(wall_friction_J.begin(), wall_friction_J.end(), 0.0);
  std::fill(damping_J.begin(), damping_J.end(), 0.0);
}

std::size_t EnergyLedger::bytes() const { return capacity_bytes(work_J, damping_J, wall_friction_J); }

}  // namespace decm
