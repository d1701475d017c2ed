// Diagnostics: what metrics.csv reports, computed on request from the state (never in
// the step loop). The costly terms (a square root per contact, the walls' geometry) are
// computed on the World's threads into per-contact arrays; every sum is then taken on
// one thread in the same fixed order as before, so the numbers are the same bits for
// any thread count (and the same as the serial code's).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/wedge.h"
#include "engine/world_impl.h"

namespace decm {

namespace {
// Per-contact and per-element terms of one metrics() call, kept between calls so that a
// row allocates nothing. One per thread that asks for metrics (each World is measured
// by the thread that steps it).
struct MetricsScratch {
  std::vector<double> ratio, el;                  // per pair: overlap / smaller radius (-1: none), elastic energy [J]
  std::vector<double> wall_ov, wall_fn, wall_el;  // per element, one wall at a time: overlap [m], force [N], energy [J]
  // per element: its contacts' normal force x branch length, summed (virial) [N m], and
  // the summed velocities of its contact neighbours [m/s] with their count
  std::vector<double> virial, nvx, nvy, ncount;
};
thread_local MetricsScratch scratch_tls;

// Elastic energy and normal force of element k against wall wa, from the current state.
struct WallState {
  double overlap = 0, fn = 0;
};
WallState wall_state(const Wall& wa, const Foot& foot, const Particles& e, std::size_t k) {
  const std::vector<double>&x = e.x, &y = e.y, &r = e.r;
  if ((wa.kind == WallKind::Base || wa.kind == WallKind::Backstop) && foot.holds(x[k], y[k])) {
    const WallGeometry g = wa.kind == WallKind::Backstop ? foot_contact(foot, x[k], y[k], r[k]) : WallGeometry{};
    if (!g.touching) return {};
    return {r[k] - g.dist, wa.law.kn * (r[k] - g.dist)};
  }
  const double along = wa.vertical ? y[k] : x[k];
  const double across = wa.vertical ? x[k] : y[k];
  const double dist_plane = wa.side * (across - wa.pos);
  double dist = dist_plane;
  if (!(along >= wa.lo && along <= wa.hi)) {
    if (dist_plane < 0) return {};
    const double ec = std::clamp(along, wa.lo, wa.hi);
    const double px = wa.vertical ? wa.pos : ec, py = wa.vertical ? ec : wa.pos;
    dist = std::hypot(px - x[k], py - y[k]);
  }
  if (dist >= r[k]) return {};
  const double overlap = r[k] - dist;
  return {overlap, wa.law.kn * overlap};
}

// What the contacts of a row sum to, each sum taken in a fixed order: pairs in pair
// order, then walls in wall order and each wall's elements in index order. Per element,
// `touching` counts its contacts up to 2, and the scratch holds its virial and its
// neighbours' velocities.
struct ContactSums {
  double max_ov = 0, sum_ov = 0;  // largest and summed overlap / smaller radius
  double el = 0;                  // elastic energy [J]
  double base_f = 0, back_f = 0;  // normal force on the base and on the backstop [N]
  std::size_t contacts = 0, wall_contacts = 0;
};

void add_pair_terms(const Particles& e, const ContactTable& c, Scheduler& sched, MetricsScratch& sc,
                    std::vector<std::uint8_t>& touching, ContactSums& s) {
  const NeighbourList& pairs = c.pairs;
  const std::vector<double>&x = e.x, &y = e.y, &r = e.r, &vx = e.vx, &vy = e.vy;
  const std::size_t np = pairs.size(), n = e.n;
  sc.ratio.resize(np);
  sc.el.resize(np);
  {
    double* ratio = sc.ratio.data();
    double* elp = sc.el.data();
    sched.run_even(static_cast<std::int64_t>(np), [&](int, int, Range range) {
      for (std::int64_t sp = range.begin; sp < range.end; ++sp) {
        const auto p = static_cast<std::size_t>(sp);
        const auto a = static_cast<std::size_t>(pairs.i[p]), b = static_cast<std::size_t>(pairs.j[p]);
        // the pair kernel's distance and overlap, bit for bit (std::hypot, which avoids an
        // overflow no pack comes near, took half of a row's metrics() at Table 1's size)
        const double ex = x[b] - x[a], ey = y[b] - y[a];
        const double ov = r[a] + r[b] - std::sqrt(ex * ex + ey * ey);
        ratio[p] = ov > 0 ? ov / std::min(r[a], r[b]) : -1.0;
        elp[p] = contact_elastic_energy(c.law, std::max(ov, 0.0), pairs.shear[p]);
      }
    });
  }
  sc.virial.assign(n, 0.0);
  sc.nvx.assign(n, 0.0);
  sc.nvy.assign(n, 0.0);
  sc.ncount.assign(n, 0.0);
  for (std::size_t p = 0; p < np; ++p) {
    if (sc.ratio[p] >= 0) {
      const auto a = static_cast<std::size_t>(pairs.i[p]), b = static_cast<std::size_t>(pairs.j[p]);
      // the contact point lies half the overlap inside each disc's rim
      const double ov = sc.ratio[p] * std::min(r[a], r[b]), fn = c.law.kn * ov;
      sc.virial[a] += fn * (r[a] - 0.5 * ov);
      sc.virial[b] += fn * (r[b] - 0.5 * ov);
      sc.nvx[a] += vx[b], sc.nvy[a] += vy[b], sc.ncount[a] += 1;
      sc.nvx[b] += vx[a], sc.nvy[b] += vy[a], sc.ncount[b] += 1;
      ++s.contacts;
      s.max_ov = std::max(s.max_ov, sc.ratio[p]);
      s.sum_ov += sc.ratio[p];
      touching[a] = static_cast<std::uint8_t>(std::min(touching[a] + 1, 2));
      touching[b] = static_cast<std::uint8_t>(std::min(touching[b] + 1, 2));
    }
    s.el += sc.el[p];
  }
}

void add_wall_terms(const Particles& e, const Walls& walls, bool settling, Scheduler& sched, MetricsScratch& sc,
                    std::vector<std::uint8_t>& touching, ContactSums& s) {
  const std::size_t n = e.n;
  const std::vector<double>& r = e.r;
  const Foot foot_at = walls.foot();
  sc.wall_ov.resize(n);
  sc.wall_fn.resize(n);
  sc.wall_el.resize(n);
  for (std::size_t q = 0; q < walls.list.size(); ++q) {
    const Wall& wq = walls.list[q];
    {
      double *wov = sc.wall_ov.data(), *wfn = sc.wall_fn.data(), *wel = sc.wall_el.data();
      sched.run_even(static_cast<std::int64_t>(n), [&](int, int, Range range) {
        for (std::int64_t sk = range.begin; sk < range.end; ++sk) {
          const auto k = static_cast<std::size_t>(sk);
          const WallState ws = wall_state(wq, foot_at, e, k);
          wov[k] = ws.overlap;
          if (ws.overlap <= 0) continue;
          wfn[k] = ws.fn;
          wel[k] = contact_elastic_energy(wq.law, ws.overlap, walls.shear[q * n + k]);
        }
      });
    }
    const double wall_v = settling ? 0.0 : wq.speed * walls.rate;  // along its normal [m/s]
    for (std::size_t k = 0; k < n; ++k) {
      const double ov = sc.wall_ov[k];
      if (ov <= 0) continue;
      sc.virial[k] += sc.wall_fn[k] * (r[k] - ov);
      (wq.vertical ? sc.nvx[k] : sc.nvy[k]) += wall_v;
      sc.ncount[k] += 1;
      ++s.wall_contacts;
      touching[k] = static_cast<std::uint8_t>(std::min(touching[k] + 1, 2));
      s.max_ov = std::max(s.max_ov, ov / r[k]);
      s.sum_ov += ov / r[k];
      s.el += sc.wall_el[k];
      if (wq.kind == WallKind::Base) s.base_f += sc.wall_fn[k];
      if (wq.kind == WallKind::Backstop || wq.kind == WallKind::UpperWall) s.back_f += sc.wall_fn[k];
    }
  }
}

// The energy budget's tallies: work in, and friction and damping by where they happened.
void add_energy_tallies(const ContactTable& c, const EnergyLedger& led, const Walls& walls, std::size_t n, Metrics& m) {
  double work = 0, internal = led.folded_friction_J, basal = 0, other_walls = 0, damp = led.folded_damping_J;
  for (std::size_t p = 0; p < c.pairs.size(); ++p) {
    internal += c.pairs.friction_J[p];
    damp += c.pairs.damping_J[p];
  }
  for (std::size_t k = 0; k < n; ++k) {
    work += led.work_J[k];
    damp += led.damping_J[k];
  }
  for (std::size_t q = 0; q < walls.list.size(); ++q) {
    double t = 0;
    for (std::size_t k = 0; k < n; ++k) t += led.wall_friction_J[q * n + k];
    (walls.list[q].kind == WallKind::Base ? basal : other_walls) += t;
  }
  m.basal_friction_J = basal;
  m.internal_friction_J = internal;
  m.wall_friction_J = other_walls;
  m.backstop_work_J = work;
  m.friction_dissipation_J = internal + basal + other_walls;
  m.damping_dissipation_J = damp;
}

// Shear box: the forces that the elements below the cut exert on those above it, per
// metre of box.
void add_shear_box_stresses(const Particles& e, const ContactTable& c, const Walls& walls, double cut_y,
                            double convergence, double length0, Metrics& m) {
  double ym = cut_y;
  for (const auto& wa : walls.list)
    if (wa.kind == WallKind::UpperWall) ym = wa.lo;  // the cut as placed
  double sx = 0, sy = 0;
  for (std::size_t p = 0; p < c.pairs.size(); ++p) {
    const auto a = static_cast<std::size_t>(c.pairs.i[p]), b = static_cast<std::size_t>(c.pairs.j[p]);
    if ((e.y[a] > ym) == (e.y[b] > ym)) continue;
    const double sgn = e.y[a] > ym ? 1.0 : -1.0;  // the force on the upper one
    sx += sgn * c.pairs.fx(p);
    sy += sgn * c.pairs.fy(p);
  }
  m.shear_strain = convergence / length0;
  m.mid_shear_stress_Pa = std::abs(sx) / length0;
  m.mid_normal_stress_Pa = sy / length0;
  m.bulk_friction = m.mid_normal_stress_Pa > 0 ? m.mid_shear_stress_Pa / m.mid_normal_stress_Pa : 0.0;
}

// The wedge's mean pressure from its elements' virial, over the area they fill at the
// solid fraction of the triangular lattice (pi / (2 sqrt 3)), and its inertial number.
void add_wedge_pressure(const Particles& e, const MetricsScratch& sc, double xb, double toe_x, double height0,
                        double strain_speed, double density, Metrics& m) {
  const double solid = std::numbers::pi / (2.0 * std::sqrt(3.0));
  const double width = std::max(xb - toe_x, height0);  // the wedge, at least h0 wide
  double virial = 0, area = 0, diameters = 0, count = 0;
  for (std::size_t k = 0; k < e.n; ++k)
    if (e.x[k] >= xb - width && e.x[k] <= xb) {
      virial += sc.virial[k];
      area += std::numbers::pi * e.r[k] * e.r[k] / solid;
      diameters += 2.0 * e.r[k];
      count += 1;
    }
  if (count > 0 && virial > 0) {
    m.wedge_pressure_Pa = virial / (2.0 * area);
    const double strain_rate = strain_speed / width;
    m.inertial_number = strain_rate * (diameters / count) * std::sqrt(density / m.wedge_pressure_Pa);
  }
}

// The wedge: surface profile of the resting elements, toe, crest and slope; its pressure;
// where it uplifted over the measure interval, and the theory's critical friction.
void add_wedge_terms(const World::Impl& s, const MetricsScratch& sc, const std::vector<std::uint8_t>& touching,
                     Metrics& m) {
  const Config& cfg = s.cfg;
  const double height0 = s.height0;
  const Particles& e = s.particles;
  const std::size_t n = e.n;
  const double R = cfg.pack.radius_m;
  double xb = s.length0;
  for (const auto& wa : s.walls.list)
    if (wa.kind == WallKind::Backstop || wa.kind == WallKind::UpperWall) xb = wa.pos;
  const WedgeShape ws = wedge_shape(surface_profile(e.x, e.y, e.r, touching, xb, R), height0, R, xb);
  m.toe_x_m = ws.toe_x_m;
  m.surface_slope_deg = ws.alpha_deg;
  if (s.clock.phase != Phase::Settling)
    add_wedge_pressure(e, sc, xb, ws.toe_x_m, height0, s.clock.speed * s.walls.rate, cfg.pack.density_kg_m2, m);
  m.h0_m = ws.h0_m;
  m.h1_m = ws.h1_m;
  m.crest_x_m = ws.crest_x_m;
  GrowthMode gm;
  if (const MeasureTracker::Reference* ref = s.measure_reference(); ref && ref->y.size() == n) {
    std::vector<double> up(n);
    for (std::size_t k = 0; k < n; ++k) up[k] = e.y[k] - ref->y[k];
    m.measure_interval_used_m = m.convergence_m - ref->convergence_m;
    gm = growth_mode(e.x, up, e.r, ws.toe_x_m, xb, height0, R, m.measure_interval_used_m);
  } else {
    gm.x_t_m = std::max(0.0, xb - ws.toe_x_m);
  }
  m.x_w_m = gm.x_w_m;
  m.x_t_m = gm.x_t_m;
  m.uplift_x_m = gm.uplift_x_m;
  m.mode = gm.mode;
  m.mub_crit_eq12 = mub_crit_eq12(ws.alpha_deg, height0, ws.h1_m);
  m.mub_crit_eq19 = mub_crit_eq19(ws.alpha_deg, height0, ws.h1_m, gm.x_w_m, gm.x_t_m);
  m.mode_predicted = predicted_mode(cfg.base.mu, m.mub_crit_eq19);
}

}  // namespace

double World::Impl::mechanical_energy() const {
  const Metrics m = metrics();
  return m.kinetic_energy_J + m.potential_energy_J + m.elastic_energy_J;
}

Metrics World::Impl::metrics() const {
  Metrics m;
  const Particles& e = particles;
  const std::size_t n = e.n;
  const std::vector<double>&x = e.x, &y = e.y, &r = e.r, &vx = e.vx, &vy = e.vy, &mass = e.mass;
  const bool settling = clock.phase == Phase::Settling;
  const double g = cfg.time.gravity_m_s2;
  m.step = clock.step;
  m.time_s = clock.time;
  m.convergence_m = clock.convergence();
  double ke = 0, pe = 0, weight = 0;
  for (std::size_t k = 0; k < n; ++k) {
    ke += 0.5 * mass[k] * (vx[k] * vx[k] + vy[k] * vy[k]) + 0.5 * e.w[k] * e.w[k] / e.inv_i[k];
    pe += mass[k] * g * y[k];
    weight += mass[k] * g;
  }
  // elements resting on something (two contacts or more: in 2-D a disc at rest on the
  // pile needs two supports): the wedge's surface and height are measured on these, so
  // that an element in flight, or bouncing down the slope, does not count
  std::vector<std::uint8_t> touching(n, 0);
  MetricsScratch& sc = scratch_tls;
  ContactSums cs;
  add_pair_terms(e, contacts, sched, sc, touching, cs);
  add_wall_terms(e, walls, settling, sched, sc, touching, cs);
  add_energy_tallies(contacts, energy, walls, n, m);
  m.kinetic_energy_J = ke;
  m.potential_energy_J = pe;
  m.elastic_energy_J = cs.el;
  m.energy_residual_J = settling ? 0.0
                                 : (ke + pe + cs.el) - energy.energy0_J - m.backstop_work_J + m.friction_dissipation_J +
                                       m.damping_dissipation_J;
  m.base_force_N = cs.base_f;
  m.weight_N = weight;
  m.backstop_force_N = cs.back_f;
  m.max_overlap_ratio = cs.max_ov;
  const std::size_t all = cs.contacts + cs.wall_contacts;
  m.mean_overlap_ratio = all ? cs.sum_ov / double(all) : 0.0;
  m.contacts_per_element = n ? double(2 * cs.contacts + cs.wall_contacts) / double(n) : 0.0;
  double top = 0;
  for (std::size_t k = 0; k < n; ++k)
    if (touching[k] >= 2) top = std::max(top, y[k] + r[k]);
  m.max_height_m = top;
  m.max_force_ratio = settle.last_max_force_ratio;
  m.ans_m = settling ? 0.0 : average_neighbour_shift(measures.initial_pairs, x, y);
  double pe_gained = 0, ke_fluct = 0;
  for (std::size_t k = 0; k < n; ++k) {
    pe_gained += mass[k] * g * (y[k] - origins.y0[k]);
    // an element touching nothing is in flight: all of its motion counts
    const double c = sc.ncount[k] > 0 ? 1.0 / (1.0 + sc.ncount[k]) : 0.0;
    const double ux = vx[k] - (vx[k] + sc.nvx[k]) * c, uy = vy[k] - (vy[k] + sc.nvy[k]) * c;
    ke_fluct += 0.5 * mass[k] * (ux * ux + uy * uy);
  }
  if (!settling && pe_gained > 0) {
    m.ke_ratio = ke / pe_gained;
    m.fluct_ke_ratio = ke_fluct / pe_gained;
  }
  if (cfg.shear_box.enabled)
    add_shear_box_stresses(e, contacts, walls, cfg.shear_box.split_height * height0, clock.convergence(), length0, m);
  add_wedge_terms(*this, sc, touching, m);
  return m;
}

}  // namespace decm
