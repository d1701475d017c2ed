#pragma once
// Wall forces, the phase after the pair forces: each element near a wall (a wall
// candidate, ContactTable's rebuild lists them) against each wall it may touch, with the
// contact law of contact_law.h and the wall moving as a contact neighbour would
// (engine/wall_contact.h has the geometry). Any thread, on its own candidates.
#include <cstddef>
#include <cstdint>

#include "engine/wall_contact.h"

namespace decm {

// What the phase reads and writes: per-element arrays indexed by element, the per-wall
// ones by wall * n + element. Plain pointers into the World's arrays, one per step.
struct WallForceArgs {
  const std::int32_t* candidates;  // elements that may touch a wall, in index order
  const std::uint8_t* mask;        // per element: bit q set if it may touch wall q
  const Wall* walls;
  std::size_t n_walls;
  Foot foot;       // the backstop's rounded foot where it is now (radius 0: none)
  std::int64_t n;  // elements
  const double *x, *y, *vx, *vy, *w, *dx, *dy, *dth, *r;
  double* shear;         // elastic shear force of each wall contact [N], [wall * n + e]
  double* friction_J;    // friction at each wall contact [J], [wall * n + e]
  double* damping_J;     // wall-contact damping of each element [J]
  double* work_J;        // work done on each element by moving walls [J]
  double *fx, *fy, *tq;  // each candidate's summed wall force [N] and torque [N m], written
  double rate;           // the moving walls' speed now over their full speed (the ramp)
  bool settling;         // walls stand still while the pack settles
  double dt;             // [s]
  double ks_inv;         // 1 / ks, 0 without shear stiffness [m/N]
};

// Candidates [c0, c1) (indices into candidates). Returns the largest overlap / radius of
// their wall contacts (0 if none touches).
double wall_forces(const WallForceArgs& a, std::int64_t c0, std::int64_t c1);

}  // namespace decm
