#pragma once
// Rigid walls and where an element touches one: the one geometry the step's wall
// contacts, the diagnostics and the instability report share. Plain values and functions;
// any thread.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "engine/contact_law.h"
#include "engine/frame.h"

namespace decm {

// A rigid straight wall, axis-aligned, possibly finite (the shear box's split right
// wall). `side` says where the elements are: +1 on the side of larger coordinate (the
// base has elements above it, the left wall to its right), -1 the other (backstop).
// Snapshots and the state hash take it as raw bytes, so its padding is spelt out as
// members that are always zero: a copy made member by member (the shear box's upper
// wall from the lower) would otherwise leave those bytes as whatever the heap held.
struct Wall {
  WallKind kind = WallKind::Fixed;
  bool vertical = false;  // plane x = pos (true) or y = pos (false)
  std::uint8_t zero_after_vertical[3] = {};
  double pos = 0;    // current plane coordinate [m]
  double pos0 = 0;   // at the start of compression [m]
  double speed = 0;  // velocity along the plane's normal axis once compressing [m/s]
  std::int32_t side = +1;
  std::int32_t zero_after_side = 0;
  double lo = -std::numeric_limits<double>::infinity();  // extent along the wall [m]
  double hi = std::numeric_limits<double>::infinity();
  ContactLaw law{};
};
// the layout snapshots hold (format 2)
static_assert(sizeof(Wall) == 104 && offsetof(Wall, pos) == 8 && offsetof(Wall, side) == 32 &&
              offsetof(Wall, lo) == 40 && offsetof(Wall, law) == 56);

// The backstop's rounded foot (backstop.foot_radius_m), where it is now: a quarter circle
// of `radius` centred at (x, radius), joining the base (y = 0, left of x) to the
// backstop's plane (x + radius, above y = radius). An element whose centre lies in its
// quadrant touches the arc alone, never the base or the backstop's plane; at the
// quadrant's edges the arc's contact is the plane's (the same overlap and normal).
struct Foot {
  double radius = 0;  // [m]; 0: a sharp corner
  double x = 0;       // the arc's centre is at (x, radius) [m]
  bool holds(double ex, double ey) const { return radius > 0 && ex > x && ey < radius; }
};

// An element's contact with one wall: the distance from its centre to the wall's surface
// along the normal, which is its lever arm [m], and the unit normal from the centre
// towards the surface. touching is false when the element is clear of the wall.
struct WallGeometry {
  bool touching = false;
  double dist = 0, nx = 0, ny = 0;
};

// The contact with the arc of the foot, for an element whose centre the foot holds.
inline WallGeometry foot_contact(const Foot& foot, double x, double y, double r) {
  const double ex = x - foot.x, ey = y - foot.radius, d = std::sqrt(ex * ex + ey * ey);
  WallGeometry g;
  g.dist = foot.radius - d;
  if (!(g.dist < r) || !(d > 0)) return {};
  g.nx = ex / d;
  g.ny = ey / d;
  g.touching = true;
  return g;
}

// The contact with wall `wa` (a plane, possibly ending at lo/hi, where the element meets
// the end as a point). The foot replaces the base and the backstop's plane in its quadrant.
inline WallGeometry wall_contact(const Wall& wa, const Foot& foot, double x, double y, double r) {
  if ((wa.kind == WallKind::Base || wa.kind == WallKind::Backstop) && foot.holds(x, y))
    return wa.kind == WallKind::Backstop ? foot_contact(foot, x, y, r) : WallGeometry{};
  const double along = wa.vertical ? y : x;
  const double across = wa.vertical ? x : y;
  const double dist_plane = wa.side * (across - wa.pos);
  if (dist_plane >= r) return {};
  WallGeometry g;
  if (along >= wa.lo && along <= wa.hi) {
    g.dist = dist_plane;
    g.nx = wa.vertical ? -wa.side : 0.0;
    g.ny = wa.vertical ? 0.0 : -wa.side;
  } else {
    if (dist_plane < 0) return {};  // beyond a finite wall's end, on its far side
    const double e = std::clamp(along, wa.lo, wa.hi);
    const double ex = (wa.vertical ? wa.pos : e) - x, ey = (wa.vertical ? e : wa.pos) - y;
    g.dist = std::sqrt(ex * ex + ey * ey);
    if (!(g.dist > 0) || g.dist >= r) return {};
    g.nx = ex / g.dist;
    g.ny = ey / g.dist;
  }
  g.touching = true;
  return g;
}

}  // namespace decm
