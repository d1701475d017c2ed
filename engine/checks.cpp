// The diagnosis of a step that went wrong (checks.h).
#include "engine/checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace decm {

double response_speed(const Config& c) {
  const double R = c.pack.radius_m;
  const double m = c.pack.density_kg_m2 * std::numbers::pi * R * R;
  return 2.0 * R * std::sqrt(c.material.kn_N_m / m);
}

namespace {
// What most likely drove an overlap past its limit at element k, for the Unstable message
// (rare path): each hard case of docs/PERFORMANCE.md "Hard cases" has its own cause. (A
// backstop too fast never gets here: step_once refuses it before any force.)
std::string overlap_cause(const World::Impl& w, std::size_t k) {
  const Config& c = w.cfg;
  const double R = c.pack.radius_m;
  char b[640];
  if (w.clock.phase == Phase::Settling) {
    std::snprintf(b, sizeof b,
                  "while settling: the pile's own weight (%d rows) presses the elements together by too large a "
                  "fraction of R for kn = %.3g N/m (material.kn_N_m), or the time step is too large",
                  c.pack.rows, c.material.kn_N_m);
    return b;
  }
  for (const Wall& wa : w.walls.list)
    if (wa.vertical && wa.speed != 0 && std::abs(w.particles.x[k] - wa.pos) < 4.0 * R && w.particles.y[k] < 3.0 * R) {
      // Two ways in (docs/PHYSICS.md, "The corner"): the load of the underthrust
      // sheet, which a stiffer contact carries at a proportionally smaller overlap, and a
      // bottom row welded to the base (mu_b far above mu_e), which only a crush can shorten.
      if (w.walls.foot_radius > 0 && c.base.mu >= 10.0)
        std::snprintf(b, sizeof b,
                      "the element is jammed in the corner, at the backstop's rounded foot: the base (mu %.3g, far "
                      "above the elements' %.3g) welds the bottom row, which cannot slide along it, and the backstop "
                      "can move it only by crushing it against the foot; the overlap under a given load falls as "
                      "1/kn (material.kn_N_m and ks_N_m)",
                      c.base.mu, c.material.mu);
      else if (w.walls.foot_radius > 0)
        std::snprintf(
            b, sizeof b,
            "the element is jammed in the corner, at the backstop's rounded foot (radius %.3g m), between the base "
            "(mu %.3g) and the backstop (mu %.3g); the overlap under a given load falls as 1/kn "
            "(material.kn_N_m and ks_N_m)",
            w.walls.foot_radius, c.base.mu, c.backstop.mu);
      else
        std::snprintf(
            b, sizeof b,
            "the element is jammed in the corner of the base (mu %.3g) and the backstop (mu %.3g), a sharp one: "
            "held by friction on both walls it can neither slide nor roll with mu >= 1 on both, and the "
            "bottom row pushed into the corner can only be bulldozed along the base; a rounded foot "
            "(backstop.foot_radius_m, e.g. %.3g) turns it up the backstop (docs/PHYSICS.md, \"The corner\")",
            c.base.mu, c.backstop.mu, 2.0 * R);
      return b;
    }
  return "the time step is too large for this stiffness, the backstop too fast, or elements jammed against a wall";
}
}  // namespace

void check_backstop_speed(const World::Impl& w) {
  if (!(w.limits.backstop_fraction > kMaxBackstopFraction)) return;
  char msg[400];
  std::snprintf(msg, sizeof msg,
                "the backstop moves at %.4g m/s, %.2g of the speed 2R sqrt(kn/m) = %.4g m/s at which the pack "
                "responds (at most %.2g for a quasi-static run): it strikes faster than the pack can get out of "
                "the way (backstop.step_m)",
                w.clock.speed, w.limits.backstop_fraction, response_speed(w.cfg), kMaxBackstopFraction);
  throw Unstable(msg);
}

// The step an Unstable message names: the settling step while settling, else the
// compression step.
static long long step_of(const World::Impl& w) {
  return static_cast<long long>(w.clock.phase == Phase::Settling ? w.settle.steps : w.clock.step);
}

void throw_pair_too_deep(const World::Impl& w) {
  std::size_t worst = 0;
  double wr = -1;
  const auto& x = w.particles.x;
  const auto& y = w.particles.y;
  const auto& r = w.particles.r;
  for (std::size_t p = 0; p < w.contacts.pairs.size(); ++p) {
    const auto a = static_cast<std::size_t>(w.contacts.pairs.i[p]), b = static_cast<std::size_t>(w.contacts.pairs.j[p]);
    const double ov = r[a] + r[b] - std::hypot(x[b] - x[a], y[b] - y[a]);
    const double rr = ov / std::min(r[a], r[b]);
    if (!(rr <= wr)) {
      wr = rr;
      worst = p;
    }
  }
  const auto a = static_cast<std::size_t>(w.contacts.pairs.i[worst]),
             b = static_cast<std::size_t>(w.contacts.pairs.j[worst]);
  char msg[1024];
  std::snprintf(msg, sizeof msg,
                "overlap of elements %zu and %zu is %.3g of the radius (limit %.3g) at step %lld (t = %.4g s), "
                "near x = %.1f m, y = %.1f m: %s",
                a, b, wr, w.limits.max_overlap, step_of(w), w.clock.time, x[a], y[a], overlap_cause(w, a).c_str());
  throw Unstable(msg);
}

void throw_runaway(const World::Impl& w) {
  const double v2_limit = w.limits.speed_m_s * w.limits.speed_m_s;
  std::size_t k = 0;
  while (k + 1 < w.particles.n &&
         w.particles.vx[k] * w.particles.vx[k] + w.particles.vy[k] * w.particles.vy[k] <= v2_limit)
    ++k;
  char msg[512];
  std::snprintf(msg, sizeof msg,
                "element %zu moves at %.4g m/s (limit %.4g m/s, %s) at step %lld (t = %.4g s), near x = %.1f m, "
                "y = %.1f m: the kinetic energy ran away; the time step is too large or the damping too small",
                k, std::sqrt(w.particles.vx[k] * w.particles.vx[k] + w.particles.vy[k] * w.particles.vy[k]),
                w.limits.speed_m_s, std::isfinite(w.particles.vx[k] + w.particles.vy[k]) ? "finite" : "not a number",
                step_of(w), w.clock.time, w.particles.x[k], w.particles.y[k]);
  throw Unstable(msg);
}

void throw_wall_too_deep(const World::Impl& w) {
  std::size_t worst = 0, worst_wall = 0;
  double wr = -1;
  const Foot ft = w.walls.foot();
  for (std::size_t q = 0; q < w.walls.list.size(); ++q)
    for (std::size_t k = 0; k < w.particles.n; ++k) {
      const WallGeometry gk = wall_contact(w.walls.list[q], ft, w.particles.x[k], w.particles.y[k], w.particles.r[k]);
      const double rr = gk.touching ? (w.particles.r[k] - gk.dist) / w.particles.r[k] : 0.0;
      if (!(rr <= wr)) {
        wr = rr;
        worst = k;
        worst_wall = q;
      }
    }
  char msg[1024];
  std::snprintf(msg, sizeof msg,
                "element %zu is pressed %.3g of its radius into wall %zu (limit %.3g) at step %lld (t = %.4g s), "
                "near x = %.1f m, y = %.1f m: %s",
                worst, wr, worst_wall, w.limits.wall_overlap, step_of(w), w.clock.time, w.particles.x[worst],
                w.particles.y[worst], overlap_cause(w, worst).c_str());
  throw Unstable(msg);
}

void throw_not_settled(const World::Impl& w) {
  char msg[256];
  std::snprintf(msg, sizeof msg,
                "the pack did not settle in %lld steps (largest net force %.3g of the weight, criterion %.3g; "
                "dt is %.3g of the %s integrator's stability limit)",
                static_cast<long long>(w.settle.steps), w.settle.last_max_force_ratio, w.cfg.settle.force_ratio,
                w.clock.dt / decm::stability_limit_s(w.cfg), w.cfg.time.integrator.c_str());
  throw Unstable(msg);
}

}  // namespace decm
