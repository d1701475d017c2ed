// Wall forces (wall_forces.h): each wall acts like a contact neighbour moving with the wall.
#include "engine/wall_forces.h"

#include <algorithm>
#include <cmath>

namespace decm {

double wall_forces(const WallForceArgs& a, std::int64_t c, std::int64_t c_end) {
  double max_ratio = 0;
  const double h = a.dt;
  for (; c < c_end; ++c) {
    const auto k = static_cast<std::size_t>(a.candidates[c]);
    const unsigned wmask = a.mask[k];
    const double xk = a.x[k], yk = a.y[k], rk = a.r[k];
    double Fx = 0, Fy = 0, T = 0;
    for (std::size_t q = 0; q < a.n_walls; ++q) {
      if (!((wmask >> q) & 1u)) continue;  // not near this wall: no contact, no history
      const Wall& wa = a.walls[q];
      const double along = wa.vertical ? yk : xk;
      const double across = wa.vertical ? xk : yk;
      const double dist_plane = wa.side * (across - wa.pos);
      const std::size_t qk = q * static_cast<std::size_t>(a.n) + k;
      double& s = a.shear[qk];
      // the backstop's rounded foot holds this element: the arc replaces the base and the
      // backstop's plane (engine/wall_contact.h)
      const bool on_foot = a.foot.holds(xk, yk) && (wa.kind == WallKind::Base || wa.kind == WallKind::Backstop);
      const WallGeometry arc =
          on_foot && wa.kind == WallKind::Backstop ? foot_contact(a.foot, xk, yk, rk) : WallGeometry{};
      if (on_foot ? !arc.touching : dist_plane >= rk) {  // clear of the wall: most elements
        if (s != 0.0) {
          a.friction_J[qk] += 0.5 * s * s * a.ks_inv;
          s = 0.0;
        }
        continue;
      }
      double nx, ny, dist;
      if (on_foot) {
        dist = arc.dist;
        nx = arc.nx;
        ny = arc.ny;
      } else if (along >= wa.lo && along <= wa.hi) {
        dist = dist_plane;
        nx = wa.vertical ? -wa.side : 0.0;
        ny = wa.vertical ? 0.0 : -wa.side;
      } else {
        if (dist_plane < 0) {  // beyond a finite wall's end, on its far side
          s = 0.0;
          continue;
        }
        const double e = std::clamp(along, wa.lo, wa.hi);
        const double px = wa.vertical ? wa.pos : e, py = wa.vertical ? e : wa.pos;
        const double ex = px - xk, ey = py - yk;
        dist = std::sqrt(ex * ex + ey * ey);
        if (dist <= 0) continue;
        nx = ex / dist;
        ny = ey / dist;
      }
      if (dist >= rk) {
        if (s != 0.0) {
          a.friction_J[qk] += 0.5 * s * s * a.ks_inv;
          s = 0.0;
        }
        continue;
      }
      const double overlap = rk - dist;
      const double tx = -ny, ty = nx;
      const double wvx = wa.vertical && !a.settling ? wa.speed * a.rate : 0.0;
      const double wvy = !wa.vertical && !a.settling ? wa.speed * a.rate : 0.0;
      const double rvx = a.vx[k] - wvx, rvy = a.vy[k] - wvy;
      const double vn = rvx * nx + rvy * ny;
      const double vt = rvx * tx + rvy * ty + a.w[k] * dist;
      const double slip = (a.dx[k] - wvx * h) * tx + (a.dy[k] - wvy * h) * ty + a.dth[k] * dist;
      const ContactForce f = contact_force(wa.law, overlap, vn, vt, slip, s, h);
      const double cfx = -f.fn * nx + f.ft * tx, cfy = -f.fn * ny + f.ft * ty;
      Fx += cfx;
      Fy += cfy;
      T += dist * f.ft;
      a.friction_J[qk] += f.friction_J;
      a.damping_J[k] += f.damping_J;
      a.work_J[k] += (cfx * wvx + cfy * wvy) * h;
      max_ratio = std::max(max_ratio, overlap / rk);
    }
    a.fx[k] = Fx;
    a.fy[k] = Fy;
    a.tq[k] = T;
  }
  return max_ratio;
}

}  // namespace decm
