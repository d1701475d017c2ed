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

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

// Dashpots: a fraction of the critical value 2 sqrt(k m) of an element of radius R; for
// a pair of equal elements and for a wall it is the same dashpot (as in the paper).
static ContactLaw law_for(const Config& c, double mu, double cohesion) {
  const double R = c.pack.radius_m;
  const double m = c.pack.density_kg_m2 * std::numbers::pi * R * R;
  const double kn = c.material.kn_N_m, ks = c.material.ks_N_m;
  return {kn, ks,      2.0 * c.material.damping * std::sqrt(kn * m), 2.0 * c.material.damping * std::sqrt(ks * m),
          mu, cohesion};
}

void World::Impl::init(const Config& c) { init(c, make_pack(c)); }

void World::Impl::init(const Config& c, Pack pk) {
  cfg = c;
  // the World's threads: OpenMP's default when it is made (World::set_threads changes it)
  sched.set_threads(omp_get_max_threads());
  n = pk.x.size();
  if (n == 0) throw ConfigError(c.source, 0, "pack", "the pack has no elements");
  x = std::move(pk.x);
  y = std::move(pk.y);
  r = std::move(pk.r);
  layer = std::move(pk.layer);
  rng = pk.rng;
  length0 = pk.length_m;
  height0 = pk.height_m;
  th.assign(n, 0.0);
  vx.assign(n, 0.0);
  vy.assign(n, 0.0);
  w.assign(n, 0.0);
  dx.assign(n, 0.0);
  dy.assign(n, 0.0);
  dth.assign(n, 0.0);
  fx.assign(n, 0.0);
  fy.assign(n, 0.0);
  tq.assign(n, 0.0);
  mass.resize(n);
  inv_m.resize(n);
  inv_i.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    mass[k] = c.pack.density_kg_m2 * std::numbers::pi * r[k] * r[k];
    inv_m[k] = 1.0 / mass[k];
    inv_i[k] = 1.0 / (0.5 * mass[k] * r[k] * r[k]);
  }
  x0 = x;
  y0 = y;
  elem_work_J.assign(n, 0.0);
  elem_damping_J.assign(n, 0.0);
  scratch.assign(n, 0.0);

  const double R = c.pack.radius_m;
  const double m = c.pack.density_kg_m2 * std::numbers::pi * R * R;  // element of radius R
  const double kn = c.material.kn_N_m;
  // dt is a fraction of the period of a one-element oscillator, 2 pi sqrt(m/k)
  dt = c.time.dt_over_period * 2.0 * std::numbers::pi * std::sqrt(m / kn);
  verlet = c.time.integrator == "verlet";
  pair_law = law_for(c, c.material.mu, c.material.cohesion_N);
  settle_gamma = c.settle.damping * std::sqrt(kn / m);
  // runaway: faster than an elastic wave crosses two elements, or 50 x the free fall
  // from the pack's height, or 50 x the backstop
  speed_limit =
      std::max(2.0 * R * std::sqrt(kn / m), 50.0 * std::sqrt(2.0 * c.time.gravity_m_s2 * std::max(height0, R)));

  // backstop speed
  if (c.motion.speed_m_s > 0)
    speed = c.motion.speed_m_s;
  else if (c.motion.step_m > 0)
    speed = c.motion.step_m / dt;
  else
    speed = c.motion.strain_per_step * length0 / dt;
  speed_limit = std::max(speed_limit, 50.0 * speed);
  // The neighbour list's skin: a quarter of R, or room for about 25 steps of the
  // backstop (skin / 2 = 25 steps) when it moves farther than that per step, up to 0.75 R.
  // In a close pack the next shell of neighbours is 1.46 R beyond contact, so a wider
  // skin lists hardly more pairs, and the list is rebuilt 3 times less often at 33 x
  // Table 1's dt (docs/PERFORMANCE.md); the paper's and the classroom's steps keep 0.25 R.
  skin = std::clamp(50.0 * speed * dt, 0.25 * R, 0.75 * R);
  backstop_fraction = speed / response_speed(c);
  const double travel = c.shear_box.enabled ? c.shear_box.strain * length0 : c.motion.shortening * length0;
  // the start-up covers ramp_m in ramp_s, half the time at full speed would take
  ramp_s = speed > 0 ? 2.0 * c.motion.ramp_m / speed : 0.0;
  // no moving wall: the run goes on until stopped; the ramp's lag is travelled at the end
  total_steps = speed > 0 ? static_cast<std::int64_t>(std::ceil((travel + c.motion.ramp_m) / (speed * dt) - 1e-9))
                          : std::numeric_limits<std::int64_t>::max() / 2;

  place_walls();
  foot_radius = c.backstop.enabled && c.base.enabled && !c.shear_box.enabled ? c.motion.foot_radius_m : 0.0;
  wall_shear.assign(walls.size() * n, 0.0);
  wall_friction_J.assign(walls.size() * n, 0.0);
  wall_fx.assign(n, 0.0);
  wall_fy.assign(n, 0.0);
  wall_tq.assign(n, 0.0);
  top_stress = c.shear_box.enabled ? c.shear_box.top_stress_Pa : 0.0;
  top_y = height0 - 0.25 * R;
  rebuild();
  if (!c.settle.enabled) begin_compression();
  // velocity Verlet needs the forces of the starting state (and makes their half kick)
  if (verlet) sched.host([&] { forces_and_update(false); });
}

void World::Impl::place_walls() {
  walls.clear();
  const auto wall = [&](WallDraw::Kind kind, bool vertical, double pos, int side, const WallConfig& wc) {
    Wall wa;
    wa.kind = kind;
    wa.vertical = vertical;
    wa.pos = wa.pos0 = pos;
    wa.side = side;
    wa.law = law_for(cfg, wc.mu, wc.cohesion_N);
    return wa;
  };
  if (cfg.base.enabled) walls.push_back(wall(WallDraw::Base, false, 0.0, +1, cfg.base));
  if (cfg.left.enabled) walls.push_back(wall(WallDraw::Left, true, 0.0, +1, cfg.left));
  if (cfg.backstop.enabled) {
    if (cfg.shear_box.enabled) {
      // Cut the right wall at the top of a row, not through one: an element straddling
      // the cut would be jammed between the moving wall's lower end and the full lower
      // box and crushed (a real shear box leaves a gap between its two frames).
      const double R = cfg.pack.radius_m, dy_row = R * std::sqrt(3.0);
      const double row = std::round((cfg.shear_box.split_height * height0 - 2.0 * R) / dy_row);
      const double split = 2.0 * R + std::max(0.0, row) * dy_row;
      Wall lower = wall(WallDraw::Fixed, true, length0, -1, cfg.backstop);
      lower.hi = split;
      walls.push_back(lower);
      Wall upper = lower;
      upper.kind = WallDraw::UpperWall;
      upper.lo = split;
      upper.hi = kInf;
      upper.speed = -speed;
      walls.push_back(upper);
    } else {
      Wall bs = wall(WallDraw::Backstop, true, length0, -1, cfg.backstop);
      bs.speed = -speed;
      walls.push_back(bs);
    }
  }
}

void World::Impl::rebuild() {
  pairs.build(x, y, r, skin, pair_law.ks, &friction_J, &damping_J, sched);
  // wall candidates: elements within a skin of a wall's plane (and so of its ends)
  wall_mask.resize(n);
  wall_pos_ref.resize(walls.size());
  for (std::size_t q = 0; q < walls.size(); ++q) wall_pos_ref[q] = walls[q].pos;
  sched.run_even(static_cast<std::int64_t>(n), [&](int, int, Range e) {
    for (auto k = static_cast<std::size_t>(e.begin); k < static_cast<std::size_t>(e.end); ++k) {
      std::uint8_t mask = 0;
      for (std::size_t q = 0; q < walls.size(); ++q) {
        const Wall& wa = walls[q];
        const double across = wa.vertical ? x[k] : y[k];
        const double reach = r[k] + skin;
        // the backstop's foot: elements that may reach the arc before the next rebuild
        const bool near_foot = wa.kind == WallDraw::Backstop && foot_radius > 0 &&
                               x[k] > wa.pos - foot_radius - reach && y[k] < foot_radius + reach;
        if (wa.side * (across - wa.pos) < reach || near_foot) mask |= static_cast<std::uint8_t>(1u << q);
      }
      wall_mask[k] = mask;
    }
  });
  refresh_wall_candidates();
  max_disp_since_build = 0;
  ++profile.rebuilds;
}

void World::Impl::refresh_wall_candidates() {
  wall_cand.clear();
  for (std::size_t k = 0; k < wall_mask.size(); ++k)
    if (wall_mask[k] != 0) wall_cand.push_back(static_cast<std::int32_t>(k));
}

std::size_t World::Impl::bytes() const {
  std::size_t b = sizeof(*this);
  const auto add = [&b](const auto& v) { b += v.capacity() * sizeof(v[0]); };
  for (const auto* v : {&x,
                        &y,
                        &th,
                        &vx,
                        &vy,
                        &w,
                        &dx,
                        &dy,
                        &dth,
                        &fx,
                        &fy,
                        &tq,
                        &r,
                        &inv_m,
                        &inv_i,
                        &mass,
                        &x0,
                        &y0,
                        &wall_shear,
                        &elem_work_J,
                        &wall_friction_J,
                        &elem_damping_J,
                        &scratch,
                        &wall_pos_ref,
                        &wall_fx,
                        &wall_fy,
                        &wall_tq,
                        &pairs.shear,
                        &pairs.sfx,
                        &pairs.sfy,
                        &pairs.st,
                        &pairs.friction_J,
                        &pairs.damping_J,
                        &pairs.x_ref,
                        &pairs.y_ref})
    add(*v);
  for (const auto* v :
       {&layer, &wall_cand, &pairs.i, &pairs.j, &pairs.slot_i, &pairs.slot_j, &pairs.inc_start, &pairs.inc})
    add(*v);
  b += pairs.scratch_bytes();
  add(initial_pairs);
  add(packed);
  add(wall_mask);
  add(walls);
  return b;
}

Foot World::Impl::foot() const {
  Foot f;
  if (foot_radius > 0)
    for (const Wall& wa : walls)
      if (wa.kind == WallDraw::Backstop) f = Foot{foot_radius, wa.pos - foot_radius};
  return f;
}

double World::Impl::backstop_time() const {
  if (time < ramp_s)  // the integral of the half-cosine rise of the speed
    return 0.5 * time - ramp_s / (2.0 * std::numbers::pi) * std::sin(std::numbers::pi * time / ramp_s);
  return time - 0.5 * ramp_s;
}

void World::Impl::begin_compression() {
  phase = Phase::Compressing;
  x0 = x;
  y0 = y;
  {
    std::vector<float> fx0(x.begin(), x.end()), fy0(y.begin(), y.end()), fr(r.begin(), r.end());
    initial_pairs = find_neighbours(fx0, fy0, fr, 1.5);
  }
  // the energy budget starts here
  friction_J = damping_J = 0;
  std::fill(pairs.friction_J.begin(), pairs.friction_J.end(), 0.0);
  std::fill(pairs.damping_J.begin(), pairs.damping_J.end(), 0.0);
  std::fill(elem_work_J.begin(), elem_work_J.end(), 0.0);
  std::fill(wall_friction_J.begin(), wall_friction_J.end(), 0.0);
  std::fill(elem_damping_J.begin(), elem_damping_J.end(), 0.0);
  time = 0;
  step = 0;
  energy0_J = mechanical_energy();
  measure.clear();
  measure.keep(0, 0.0, x, y, measure_interval());
}

double World::Impl::measure_interval() const {
  return cfg.output.measure_interval_m > 0 ? cfg.output.measure_interval_m : 4.0 * cfg.output.metrics_every_m;
}
const MeasureTracker::Reference* World::Impl::measure_reference() const {
  return phase == Phase::Settling ? nullptr : measure.reference(step, convergence(), measure_interval());
}
}  // namespace decm
