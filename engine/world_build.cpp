// Building a World: the pack, the walls, the constants the config resolves to, the first
// neighbour list, and the start of compression.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "engine/checks.h"
#include "engine/packing.h"
#include "engine/preset.h"
#include "engine/world_impl.h"

namespace decm {

void World::Impl::init(const Config& c) { init(c, make_pack(c)); }

void World::Impl::init(const Config& c, Pack pk) {
  cfg = c;
  // the World's threads: OpenMP's default when it is made (World::set_threads changes it)
  sched.set_threads(omp_get_max_threads());
  if (pk.x.empty()) throw ConfigError(c.source, 0, "pack", "the pack has no elements");
  origins.layer = std::move(pk.layer);
  rng = pk.rng;
  length0 = pk.length_m;
  height0 = pk.height_m;
  particles.init(c, pk);
  const std::size_t n = particles.n;
  origins.x0 = particles.x;
  origins.y0 = particles.y;
  settle.force_ratio.assign(n, 0.0);

  const double R = c.pack.radius_m;
  const double m = c.pack.density_kg_m2 * std::numbers::pi * R * R;  // element of radius R
  const double kn = c.material.kn_N_m;
  // dt is a fraction of the period of a one-element oscillator, 2 pi sqrt(m/k)
  double& dt = clock.dt;
  dt = c.time.dt_over_period * 2.0 * std::numbers::pi * std::sqrt(m / kn);
  verlet = c.time.integrator == "verlet";
  contacts.law = law_for(c, c.material.mu, c.material.cohesion_N);
  settle.gamma_per_s = c.settle.damping * std::sqrt(kn / m);
  // runaway: faster than an elastic wave crosses two elements, or 50 x the free fall
  // from the pack's height, or 50 x the backstop
  limits.speed_m_s =
      std::max(2.0 * R * std::sqrt(kn / m), 50.0 * std::sqrt(2.0 * c.time.gravity_m_s2 * std::max(height0, R)));

  // backstop speed
  double& speed = clock.speed;
  if (c.motion.speed_m_s > 0)
    speed = c.motion.speed_m_s;
  else if (c.motion.step_m > 0)
    speed = c.motion.step_m / dt;
  else
    speed = c.motion.strain_per_step * length0 / dt;
  limits.speed_m_s = std::max(limits.speed_m_s, 50.0 * speed);
  // The neighbour list's skin: a quarter of R, or room for about 25 steps of the
  // backstop (skin / 2 = 25 steps) when it moves farther than that per step, up to 0.75 R.
  // In a close pack the next shell of neighbours is 1.46 R beyond contact, so a wider
  // skin lists hardly more pairs, and the list is rebuilt 3 times less often at 33 x
  // Table 1's dt (docs/PERFORMANCE.md); the paper's and the classroom's steps keep 0.25 R.
  contacts.skin = std::clamp(50.0 * speed * dt, 0.25 * R, 0.75 * R);
  limits.backstop_fraction = speed / response_speed(c);
  const double travel = c.shear_box.enabled ? c.shear_box.strain * length0 : c.motion.shortening * length0;
  // the start-up covers ramp_m in ramp_s, half the time at full speed would take
  clock.ramp_s = speed > 0 ? 2.0 * c.motion.ramp_m / speed : 0.0;
  // no moving wall: the run goes on until stopped; the ramp's lag is travelled at the end
  clock.total_steps = speed > 0 ? static_cast<std::int64_t>(std::ceil((travel + c.motion.ramp_m) / (speed * dt) - 1e-9))
                                : std::numeric_limits<std::int64_t>::max() / 2;

  // the output cadence in steps, as `decm run` has always rounded it
  measures.every_steps = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::llround(c.output.metrics_every_m / std::max(speed * dt, 1e-300))));

  walls.place(c, n, length0, height0, speed);
  energy.init(n, walls.list.size());
  rebuild();
  if (!c.settle.enabled) begin_compression();
  // velocity Verlet needs the forces of the starting state (and makes their half kick)
  if (verlet) forces_and_update(false);
}

void World::Impl::rebuild() {
  contacts.rebuild(particles, energy, sched);
  walls.find_candidates(particles, contacts.skin, sched);
  ++profile.rebuilds;
}

std::size_t World::Impl::bytes() const {
  return sizeof(*this) + particles.bytes() + origins.bytes() + contacts.bytes() + walls.bytes() + energy.bytes() +
         settle.bytes() + measures.initial_pairs.capacity() * sizeof(NeighbourPair);
}

void World::Impl::begin_compression() {
  clock.phase = Phase::Compressing;
  origins.x0 = particles.x;
  origins.y0 = particles.y;
  {
    const Particles& p = particles;
    std::vector<float> fx0(p.x.begin(), p.x.end()), fy0(p.y.begin(), p.y.end()), fr(p.r.begin(), p.r.end());
    measures.initial_pairs = find_neighbours(fx0, fy0, fr, 1.5);
  }
  // the energy budget starts here
  energy.clear();
  NeighbourList& pairs = contacts.pairs;
  std::fill(pairs.friction_J.begin(), pairs.friction_J.end(), 0.0);
  std::fill(pairs.damping_J.begin(), pairs.damping_J.end(), 0.0);
  clock.time = 0;
  clock.step = 0;
  energy.energy0_J = mechanical_energy();
  measures.tracker.clear();
  keep_measure_reference();
}

void World::Impl::keep_measure_reference() {
  measures.tracker.keep(clock.step, clock.convergence(), particles.x, particles.y, measure_interval());
}

double World::Impl::measure_interval() const {
  return cfg.output.measure_interval_m > 0 ? cfg.output.measure_interval_m : 4.0 * cfg.output.metrics_every_m;
}
const MeasureTracker::Reference* World::Impl::measure_reference() const {
  return clock.phase == Phase::Settling
             ? nullptr
             : measures.tracker.reference(clock.step, clock.convergence(), measure_interval());
}
}  // namespace decm
