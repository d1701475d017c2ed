// The walls (walls.h): where the config places them, how they move, which elements may
// touch them, and the wall phase's arguments.
#include "engine/walls.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/contact_table.h"
#include "engine/energy_ledger.h"
#include "engine/parallel/scheduler.h"
#include "engine/particles.h"

namespace decm {

void Walls::place(const Config& cfg, std::size_t n, double length0, double height0, double speed) {
  list.clear();
  const auto wall = [&](WallKind kind, bool vertical, double pos, int side, const WallConfig& wc) {
    Wall wa;
    wa.kind = kind;
    wa.vertical = vertical;
    wa.pos = wa.pos0 = pos;
    wa.side = side;
    wa.law = law_for(cfg, wc.mu, wc.cohesion_N);
    return wa;
  };
  if (cfg.base.enabled) list.push_back(wall(WallKind::Base, false, 0.0, +1, cfg.base));
  if (cfg.left.enabled) list.push_back(wall(WallKind::Left, true, 0.0, +1, cfg.left));
  if (cfg.backstop.enabled) {
    if (cfg.shear_box.enabled) {
      // Cut the right wall at the top of a row, not through one: an element straddling
      // the cut would be jammed between the moving wall's lower end and the full lower
      // box and crushed (a real shear box leaves a gap between its two frames).
      const double R = cfg.pack.radius_m, dy_row = R * std::sqrt(3.0);
      const double row = std::round((cfg.shear_box.split_height * height0 - 2.0 * R) / dy_row);
      const double split = 2.0 * R + std::max(0.0, row) * dy_row;
      Wall lower = wall(WallKind::Fixed, true, length0, -1, cfg.backstop);
      lower.hi = split;
      list.push_back(lower);
      Wall upper = lower;
      upper.kind = WallKind::UpperWall;
      upper.lo = split;
      upper.hi = std::numeric_limits<double>::infinity();
      upper.speed = -speed;
      list.push_back(upper);
    } else {
      Wall bs = wall(WallKind::Backstop, true, length0, -1, cfg.backstop);
      bs.speed = -speed;
      list.push_back(bs);
    }
  }
  foot_radius = cfg.backstop.enabled && cfg.base.enabled && !cfg.shear_box.enabled ? cfg.motion.foot_radius_m : 0.0;
  shear.assign(list.size() * n, 0.0);
  fx.assign(n, 0.0);
  fy.assign(n, 0.0);
  tq.assign(n, 0.0);
  top_stress_Pa = cfg.shear_box.enabled ? cfg.shear_box.top_stress_Pa : 0.0;
  top_y_m = height0 - 0.25 * cfg.pack.radius_m;
}

void Walls::move(double tau, bool settling) {
  for (auto& wa : list) wa.pos = wa.pos0 + (settling ? 0.0 : wa.speed * tau);
}

bool Walls::moved_half_skin(double skin) const {
  for (std::size_t q = 0; q < list.size(); ++q)
    if (std::abs(list[q].pos - pos_ref[q]) > 0.5 * skin) return true;
  return false;
}

void Walls::find_candidates(const Particles& p, double skin, Scheduler& sched) {
  // elements within a skin of a wall's plane (and so of its ends)
  mask.resize(p.n);
  pos_ref.resize(list.size());
  for (std::size_t q = 0; q < list.size(); ++q) pos_ref[q] = list[q].pos;
  sched.run_even(static_cast<std::int64_t>(p.n), [&](int, int, Range e) {
    for (auto k = static_cast<std::size_t>(e.begin); k < static_cast<std::size_t>(e.end); ++k) {
      std::uint8_t m = 0;
      for (std::size_t q = 0; q < list.size(); ++q) {
        const Wall& wa = list[q];
        const double across = wa.vertical ? p.x[k] : p.y[k];
        const double reach = p.r[k] + skin;
        // the backstop's foot: elements that may reach the arc before the next rebuild
        const bool near_foot = wa.kind == WallKind::Backstop && foot_radius > 0 &&
                               p.x[k] > wa.pos - foot_radius - reach && p.y[k] < foot_radius + reach;
        if (wa.side * (across - wa.pos) < reach || near_foot) m |= static_cast<std::uint8_t>(1u << q);
      }
      mask[k] = m;
    }
  });
  refresh_candidates();
}

void Walls::refresh_candidates() {
  candidates.clear();
  for (std::size_t k = 0; k < mask.size(); ++k)
    if (mask[k] != 0) candidates.push_back(static_cast<std::int32_t>(k));
}

Foot Walls::foot() const {
  Foot f;
  if (foot_radius > 0)
    for (const Wall& wa : list)
      if (wa.kind == WallKind::Backstop) f = Foot{foot_radius, wa.pos - foot_radius};
  return f;
}

WallForceArgs Walls::force_args(const Particles& p, EnergyLedger& e, const Config& c, double dt, bool settling) {
  WallForceArgs wa{};
  wa.candidates = candidates.data();
  wa.mask = mask.data();
  wa.walls = list.data();
  wa.n_walls = list.size();
  wa.foot = foot();  // (after this step's walls were placed)
  wa.n = static_cast<std::int64_t>(p.n);
  wa.x = p.x.data(), wa.y = p.y.data(), wa.vx = p.vx.data(), wa.vy = p.vy.data(), wa.w = p.w.data();
  wa.dx = p.dx.data(), wa.dy = p.dy.data(), wa.dth = p.dth.data(), wa.r = p.r.data();
  wa.shear = shear.data();
  wa.friction_J = e.wall_friction_J.data();
  wa.damping_J = e.damping_J.data();
  wa.work_J = e.work_J.data();
  wa.fx = fx.data(), wa.fy = fy.data(), wa.tq = tq.data();
  wa.rate = rate;
  wa.settling = settling;
  wa.dt = dt;
  wa.ks_inv = c.material.ks_N_m > 0 ? 1.0 / c.material.ks_N_m : 0.0;
  return wa;
}

std::size_t Walls::bytes() const {
  std::size_t b = 0;
  const auto add = [&b](const auto& v) { b += v.capacity() * sizeof(v[0]); };
  for (const auto* v : {&shear, &pos_ref, &fx, &fy, &tq}) add(*v);
  add(candidates);
  add(mask);
  add(list);
  return b;
}

}  // namespace decm
